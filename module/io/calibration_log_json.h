#pragma once
// holonav.calibration-log.v1 (docs/formats.md) <-> calibration::CalibrationLog.

#include <nlohmann/json.hpp>

#include "calibration/calibration_log.h"
#include "common/result.h"

namespace holonav::io {

inline constexpr const char* kCalibrationLogFormat = "holonav.calibration-log.v1";

/// Parses and validates a log: format tag, every pose, floor samples (height finite and >= 0,
/// normal non-zero, normalised), transitions referring to existing, distinct stations.
/// Missing "transitions" means consecutive stations, kind "any".
Result<calibration::CalibrationLog> CalibrationLogFromJson(const nlohmann::json& j);

nlohmann::json CalibrationLogToJson(const calibration::CalibrationLog& log);

}  // namespace holonav::io
