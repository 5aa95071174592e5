#pragma once
// The robot's calibration motions (method.md §2, paper §4.3): move, wait until the device and
// the robot are still, record about a second, average into a station; the result is a
// calibration log for the solver.
//   two-rotation: stations at (HeadYaw, HeadPitch) = (0, 0), (+0.7, 0), (-0.7, 0) [2 yaw
//     transitions], then (0, 0), (0, -0.35), (0, 0) [2 pitch transitions]; the head moves
//     are sampled (encoders at robot_rate_hz, the device's poses from the feed), and the
//     encoders' lag behind the device is measured from them (CalibrationLog::encoder_lag);
//   horizontal: spin in place twice by spin_angle_rad, drive forward twice by
//     drive_distance_m, a floor sample at each of the 5 stations.
// Talks to the robot only through sdk::Motion; the device through a DeviceFeed.

#include <functional>
#include <string>

#include "behavior/device_feed.h"
#include "calibration/calibration_log.h"
#include "common/result.h"
#include "sdk/motion.h"

namespace holonav::behavior {

struct CalibrationMotionOptions {
  double head_speed_fraction = 0.2;   ///< of each head joint's max speed
  double head_yaw_rad = 0.7;          ///< two-rotation: HeadYaw to +/- this
  double head_pitch_rad = -0.35;      ///< two-rotation: nod to this HeadPitch
  double spin_angle_rad = 1.5;        ///< horizontal: each spin in place
  double drive_distance_m = 0.5;      ///< horizontal: each forward drive
  double still_window_s = 0.3;        ///< stillness is judged over this window
  double still_position_m = 0.004;    ///< max device position spread when still
  double still_rotation_rad = 0.008;  ///< max device rotation spread when still
  double settle_timeout_s = 10.0;     ///< give up waiting for stillness after this
  double record_s = 1.0;              ///< recording per station
  double robot_rate_hz = 100.0;       ///< robot samples per second while recording
  Status Validate() const;
};

/// A progress report: fraction in [0, 1] and what is happening now.
struct Progress {
  double fraction = 0.0;
  std::string step;
};

using ProgressCallback = std::function<void(const Progress&)>;
using CancelCheck = std::function<bool()>;

class CalibrationMotions {
 public:
  CalibrationMotions(sdk::Motion& motion, RobotClock& clock, const DeviceFeed& feed,
                     const CalibrationMotionOptions& options);

  /// Error on cancel ("cancelled"), on no device data, or when stillness never comes.
  /// The motion is stopped on every exit.
  Result<calibration::CalibrationLog> RunTwoRotation(const ProgressCallback& progress,
                                                     const CancelCheck& cancelled);
  Result<calibration::CalibrationLog> RunHorizontal(const ProgressCallback& progress,
                                                    const CancelCheck& cancelled);

 private:
  Result<calibration::Station> RecordStation(bool with_floor, const CancelCheck& cancelled);
  Status WaitUntilStill(const CancelCheck& cancelled);
  /// Turns the head (non-blocking command, polled at robot_rate_hz so that the encoders are
  /// sampled while it moves) until it is within 0.01 rad of the target and stopped.
  Status MoveHead(double yaw, double pitch, const CancelCheck& cancelled);
  void SampleEncoders();
  /// The lag from the encoder samples and the device's poses between t0 and t1; empty when the
  /// moves did not back a measurement.
  std::optional<calibration::EncoderLagMeasurement> MeasureEncoderLag(double t0, double t1) const;

  sdk::Motion& motion_;
  RobotClock& clock_;
  const DeviceFeed& feed_;
  CalibrationMotionOptions options_;
  std::vector<std::pair<double, Eigen::Quaterniond>> foot_q_head_;  ///< (robot time, encoders)
};

}  // namespace holonav::behavior
