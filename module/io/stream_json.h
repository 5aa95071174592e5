#pragma once
// The localization stream, JSON Lines (docs/formats.md): one device or robot record a line.

#include <string>
#include <variant>

#include "common/result.h"
#include "localization/stream_records.h"

namespace holonav::io {

using StreamRecord = std::variant<localization::DeviceSample, localization::RobotSample>;

/// Parses one line. Errors name the field ("device.world_T_device.position.x: missing").
Result<StreamRecord> ParseStreamLine(const std::string& line);

/// One line, without the trailing newline.
std::string StreamLine(const localization::DeviceSample& sample);
std::string StreamLine(const localization::RobotSample& sample);

}  // namespace holonav::io
