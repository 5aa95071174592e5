#include "io/json_fields.h"

#include <cmath>

#include "common/atomic_file.h"

namespace holonav::io {

std::string FieldPath(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

Result<double> FiniteNumber(const json& j, const std::string& key, const std::string& where) {
  const std::string path = FieldPath(where, key);
  if (!j.is_object()) return Error{FieldPath(where, "") + " is not an object"};
  const auto it = j.find(key);
  if (it == j.end()) return Error{path + ": missing"};
  if (!it->is_number()) return Error{path + ": not a number"};
  const double value = it->get<double>();
  if (!std::isfinite(value)) return Error{path + ": not a finite number"};
  return value;
}

Result<std::string> String(const json& j, const std::string& key, const std::string& where) {
  const std::string path = FieldPath(where, key);
  if (!j.is_object()) return Error{where + " is not an object"};
  const auto it = j.find(key);
  if (it == j.end()) return Error{path + ": missing"};
  if (!it->is_string()) return Error{path + ": not a string"};
  return it->get<std::string>();
}

Result<std::size_t> Index(const json& j, const std::string& key, const std::string& where) {
  const std::string path = FieldPath(where, key);
  if (!j.is_object()) return Error{where + " is not an object"};
  const auto it = j.find(key);
  if (it == j.end()) return Error{path + ": missing"};
  if (!it->is_number_integer() || it->get<long long>() < 0) {
    return Error{path + ": not a non-negative integer"};
  }
  return static_cast<std::size_t>(it->get<long long>());
}

Result<json> ParseJson(const std::string& text, const std::string& what) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.what() names the byte position and what the parser expected there.
    return Error{what + ": invalid JSON (" + e.what() + ")"};
  }
}

Result<json> ReadJsonFile(const std::string& path) {
  auto text = common::ReadFile(path);
  if (!text) return Error{text.error()};
  return ParseJson(*text, path);
}

}  // namespace holonav::io
