#include "service/calibration_job.h"

#include <sys/stat.h>

#include <cmath>

#include "common/atomic_file.h"
#include "io/calibration_json.h"
#include "io/json_fields.h"

namespace holonav::service {

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

Vector3d Vector3OrNan(const nlohmann::json& j) {
  Vector3d v = Vector3d::Constant(NAN);
  if (!j.is_array() || j.size() != 3) return v;
  for (int i = 0; i < 3; ++i) v[i] = j[i].is_number() ? j[i].get<double>() : NAN;
  return v;
}

/// The summary of a holonav.calibration.v1 document (validated by the caller).
CalibrationSummary SummaryFromJson(const nlohmann::json& doc, const Isometry3d& head_T_device) {
  CalibrationSummary s;
  s.head_T_device = head_T_device;
  s.method = doc.value("method", "");
  s.created = doc.value("created", "");
  if (doc.contains("stddev") && doc["stddev"].is_object()) {
    s.stddev_translation_m = Vector3OrNan(doc["stddev"].value("translation_m", nlohmann::json()));
    s.stddev_rotation_rad = Vector3OrNan(doc["stddev"].value("rotation_rad", nlohmann::json()));
  }
  if (doc.contains("residual_rms") && doc["residual_rms"].is_object()) {
    for (const auto& [term, value] : doc["residual_rms"].items()) {
      if (value.is_number()) s.residual_rms[term] = value.get<double>();
    }
  }
  return s;
}

}  // namespace

CalibrationJob::CalibrationJob(sdk::Motion& motion, behavior::RobotClock& clock,
                               const behavior::DeviceFeed& feed,
                               const behavior::CalibrationMotionOptions& motions,
                               const calibration::CalibrationOptions& solver,
                               std::string calibration_path)
    : motion_(motion),
      clock_(clock),
      feed_(feed),
      motions_(motions),
      solver_(solver),
      calibration_path_(std::move(calibration_path)) {}

std::optional<CalibrationJob::Method> CalibrationJob::MethodFromName(const std::string& name) {
  if (name == "two-rotation") return Method::kTwoRotation;
  if (name == "horizontal") return Method::kHorizontal;
  return std::nullopt;
}

const char* CalibrationJob::Name(Method method) {
  return method == Method::kTwoRotation ? "two-rotation" : "horizontal";
}

Result<CalibrationInForce> CalibrationJob::Run(Method method,
                                               const behavior::ProgressCallback& progress,
                                               const behavior::CancelCheck& cancelled) {
  const bool two_rotation = method == Method::kTwoRotation;
  behavior::CalibrationMotions motions(motion_, clock_, feed_, motions_);
  auto log = two_rotation ? motions.RunTwoRotation(progress, cancelled)
                          : motions.RunHorizontal(progress, cancelled);
  if (!log || cancelled()) {
    motion_.stopMove();
    motion_.killTasksUsingResources({"Head"});
    return Error{cancelled() ? "cancelled" : log.error()};
  }
  progress({1.0, "solving"});
  const calibration::CalibrationOutcome outcome = calibration::Calibrate(
      *log, two_rotation ? calibration::Method::kTwoRotation : calibration::Method::kHorizontal,
      solver_);
  if (!outcome.ok()) return Error{"solve failed: " + outcome.message};
  nlohmann::json doc = io::CalibrationResultToJson(*outcome.result,
                                                   {{"source", "holonav service"},
                                                    {"method", Name(method)},
                                                    {"stations", log->stations.size()},
                                                    {"transitions", log->transitions.size()}},
                                                   io::NowIso8601());
  // The encoders' lag the head moves measured: the localizer's prior from now on.
  std::optional<io::EncoderLagRecord> lag;
  if (log->encoder_lag) {
    lag = io::EncoderLagRecord{log->encoder_lag->lag_s, log->encoder_lag->sigma_s};
    doc["encoder_lag"] = {
        {"lag_s", lag->lag_s}, {"sigma_s", lag->sigma_s}, {"windows", log->encoder_lag->windows}};
  }
  if (Status s = common::WriteFileAtomically(calibration_path_, doc.dump(2) + "\n"); !s.ok)
    return Error{"could not save the calibration: " + s.message};
  return CalibrationInForce{outcome.result->head_T_device,
                            SummaryFromJson(doc, outcome.result->head_T_device), lag};
}

Result<std::optional<CalibrationInForce>> CalibrationJob::Load(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::optional<CalibrationInForce>();
  auto doc = io::ReadJsonFile(path);
  Result<Isometry3d> mount =
      doc ? io::HeadTDeviceFromCalibrationJson(*doc) : Result<Isometry3d>(Error{doc.error()});
  if (!mount) {
    return Error{"the calibration file " + path + " is unusable (" + mount.error() +
                 "): calibrate again"};
  }
  auto lag = io::EncoderLagFromCalibrationJson(*doc);
  if (!lag) {
    return Error{"the calibration file " + path + " is unusable (" + lag.error() +
                 "): calibrate again"};
  }
  return std::optional<CalibrationInForce>(
      CalibrationInForce{*mount, SummaryFromJson(*doc, *mount), *lag});
}

}  // namespace holonav::service
