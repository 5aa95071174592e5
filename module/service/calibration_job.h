#pragma once
// The on-robot calibration as one job: the behavior's motions (two-rotation: the head turns
// and nods; horizontal: the base spins and drives), the solve (method.md §2), and the
// calibration file written atomically (temp file, fsync, rename), so that a crash leaves the
// previous calibration in force. Also the file's loading at start.
// Blocking: Run returns when the robot has finished moving (or was cancelled). The caller's
// progress and cancel callbacks run on the calling thread.

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "behavior/calibration_motions.h"
#include "behavior/device_feed.h"
#include "calibration/calibrate.h"
#include "common/result.h"
#include "io/calibration_json.h"
#include "sdk/motion.h"
#include "service/service_status.h"

namespace holonav::service {

/// A calibration in force: the mount and what the page shows of it.
struct CalibrationInForce {
  Eigen::Isometry3d head_T_device = Eigen::Isometry3d::Identity();
  CalibrationSummary summary;
  /// The encoders' lag, when the file recorded one (the localizer's prior then).
  std::optional<io::EncoderLagRecord> encoder_lag;
};

class CalibrationJob {
 public:
  enum class Method { kTwoRotation, kHorizontal };

  CalibrationJob(sdk::Motion& motion, behavior::RobotClock& clock, const behavior::DeviceFeed& feed,
                 const behavior::CalibrationMotionOptions& motions,
                 const calibration::CalibrationOptions& solver, std::string calibration_path);

  /// "two-rotation" / "horizontal" (the API's names), or nullopt.
  static std::optional<Method> MethodFromName(const std::string& name);
  static const char* Name(Method method);

  /// Moves the robot, solves and saves. Errors (the previous calibration stays in force, the
  /// robot is stopped): "cancelled", the motions' error (no device data, no stillness),
  /// "solve failed: ...", "could not save the calibration: ...".
  Result<CalibrationInForce> Run(Method method, const behavior::ProgressCallback& progress,
                                 const behavior::CancelCheck& cancelled);

  /// The calibration file at `path`: nullopt when there is none; an error naming the file when
  /// it is unusable (the file is left for inspection).
  static Result<std::optional<CalibrationInForce>> Load(const std::string& path);

 private:
  sdk::Motion& motion_;
  behavior::RobotClock& clock_;
  const behavior::DeviceFeed& feed_;
  behavior::CalibrationMotionOptions motions_;
  calibration::CalibrationOptions solver_;
  std::string calibration_path_;
};

}  // namespace holonav::service
