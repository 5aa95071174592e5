#include "io/calibration_json.h"

#include <cmath>
#include <ctime>

#include "io/json_fields.h"
#include "io/pose_json.h"

namespace holonav::io {

namespace {
json Finite3(const Eigen::Vector3d& v) {
  json out = json::array();
  for (int i = 0; i < 3; ++i) out.push_back(std::isfinite(v[i]) ? json(v[i]) : json(nullptr));
  return out;
}
}  // namespace

json CalibrationResultToJson(const calibration::CalibrationResult& result, const json& input,
                             const std::string& created) {
  json residuals = json::object();
  for (const auto& [name, value] : result.residual_rms) residuals[name] = value;
  json noise = json::object();
  for (const auto& [name, value] : result.noise_sigma) noise[name] = value;
  json noise_bound = json::object();  // null: not determined by the log
  for (const auto& [name, value] : result.noise_sigma_bound)
    noise_bound[name] = std::isfinite(value) ? json(value) : json(nullptr);
  return {{"format", kCalibrationFormat},
          {"method", calibration::MethodName(result.method)},
          {"head_T_device", PoseToJson(result.head_T_device)},
          {"stddev",
           {{"translation_m", Finite3(result.stddev_translation_m)},
            {"rotation_rad", Finite3(result.stddev_rotation_rad)}}},
          {"residual_rms", residuals},
          {"noise_sigma", noise},
          {"noise_sigma_bound", noise_bound},
          {"outlier_transitions", result.outliers},
          {"status", "ok"},
          {"warnings", result.warnings},
          {"solver",
           {{"initial_cost", result.initial_cost},
            {"final_cost", result.final_cost},
            {"iterations", result.iterations},
            {"linear_head_T_device", PoseToJson(result.linear_head_T_device)}}},
          {"input", input},
          {"created", created}};
}

Result<Eigen::Isometry3d> HeadTDeviceFromCalibrationJson(const json& j) {
  auto format = String(j, "format", "");
  if (!format) return Error{format.error()};
  if (*format != kCalibrationFormat) {
    return Error{"format: unknown format \"" + *format + "\" (expected " + kCalibrationFormat +
                 ")"};
  }
  auto status = String(j, "status", "");
  if (!status) return Error{status.error()};
  if (*status != "ok") return Error{"status: \"" + *status + "\", not \"ok\""};
  if (!j.contains("head_T_device")) return Error{"head_T_device: missing"};
  return PoseFromJson(j["head_T_device"], "head_T_device");
}

Result<std::optional<EncoderLagRecord>> EncoderLagFromCalibrationJson(const json& j) {
  if (!j.is_object() || !j.contains("encoder_lag")) return std::optional<EncoderLagRecord>();
  const json& e = j["encoder_lag"];
  if (!e.is_object() || !e.contains("lag_s") || !e.contains("sigma_s") || !e["lag_s"].is_number() ||
      !e["sigma_s"].is_number()) {
    return Error{"encoder_lag: expected {\"lag_s\": number, \"sigma_s\": number}"};
  }
  EncoderLagRecord r{e["lag_s"].get<double>(), e["sigma_s"].get<double>()};
  if (!(std::abs(r.lag_s) < 1.0)) return Error{"encoder_lag.lag_s: must be within ±1 s"};
  if (!(r.sigma_s > 0.0 && r.sigma_s <= 1.0))
    return Error{"encoder_lag.sigma_s: must be in (0, 1] s"};
  return std::optional<EncoderLagRecord>(r);
}

std::string NowIso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

}  // namespace holonav::io
