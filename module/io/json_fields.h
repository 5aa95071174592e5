#pragma once
// Checked access to JSON fields. Every error names the field by its path ("stations[3].
// world_T_device.orientation.w: missing") so that a person can fix the file.

#include <nlohmann/json.hpp>
#include <string>

#include "common/result.h"

namespace holonav::io {

using nlohmann::json;

/// A finite number at j[key] (integers accepted). `where` is the path of j, e.g. "pose".
Result<double> FiniteNumber(const json& j, const std::string& key, const std::string& where);

/// A string at j[key].
Result<std::string> String(const json& j, const std::string& key, const std::string& where);

/// A non-negative integer at j[key].
Result<std::size_t> Index(const json& j, const std::string& key, const std::string& where);

/// "where.key", or "key" when where is empty.
std::string FieldPath(const std::string& where, const std::string& key);

/// Parses text as JSON; the error says where the syntax broke.
Result<json> ParseJson(const std::string& text, const std::string& what);

/// Reads and parses a JSON file; errors name the file.
Result<json> ReadJsonFile(const std::string& path);

}  // namespace holonav::io
