#pragma once
// holonav.calibration.v1 (docs/formats.md): the solved mount and how sure we are of it.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "calibration/calibrate.h"
#include "common/result.h"

namespace holonav::io {

inline constexpr const char* kCalibrationFormat = "holonav.calibration.v1";

/// `input` describes what was solved from (file names, counts); `created` is ISO-8601.
nlohmann::json CalibrationResultToJson(const calibration::CalibrationResult& result,
                                       const nlohmann::json& input, const std::string& created);

/// Reads a calibration file's mount (validated: format, status "ok", the pose).
Result<Eigen::Isometry3d> HeadTDeviceFromCalibrationJson(const nlohmann::json& j);

/// The encoders' lag a calibration measured, when the file has one:
/// "encoder_lag": {"lag_s": 0.061, "sigma_s": 0.002} (seconds, against the clock mapping).
struct EncoderLagRecord {
  double lag_s = 0.0, sigma_s = 0.0;
};
/// Empty without "encoder_lag"; an error when it is there but malformed or out of range.
Result<std::optional<EncoderLagRecord>> EncoderLagFromCalibrationJson(const nlohmann::json& j);

/// Now as ISO-8601 UTC ("2026-12-14T16:03:01Z").
std::string NowIso8601();

}  // namespace holonav::io
