#pragma once
// The on-line localization of the robot's foot (method.md §1, §3), one device pose at a time:
//   map_T_foot = map_T_world · world_T_device · device_T_head · head_T_foot
// with head_T_foot from the joint encoders interpolated at the device pose's instant (never
// "the latest"), the floor correction R_add of §3, and the encoder lag compensated.
//   - Time: device stamps are mapped onto the robot clock (ClockOffsetEstimator); the encoders
//     are read `lag` later (EncoderLagEstimator), odometry at the instant itself. A device pose
//     waits until the robot samples cover the instant it needs (so the output lags the input
//     by about the encoder lag), and is dropped when they never will.
//   - Health: lost when the newest device pose is older than stale_after_s, when tracking is
//     lost, or before the first pose; suspect for suspect_hold_s after a jump (the foot moved
//     differently from what odometry says by more than jump_position_m / jump_yaw_rad). Jumps
//     are reported, never smoothed into the path.
//   - Re-anchoring hook: the device's horizontal distance from the anchor in use.
// Plain data in, plain data out; not thread-safe (one thread feeds it).

#include <Eigen/Geometry>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "common/result.h"
#include "localization/stream_records.h"
#include "localization/time_alignment.h"

namespace holonav::localization {

/// Pepper's HipPitch axis above base_footprint at zero leg angles (URDF: 0.334 + 0.268 m):
/// where its torso sways.
inline const Eigen::Vector3d kPepperHipPivotInFoot(0.0, 0.0, 0.602);

enum class LocalizationState { kInitializing, kOk, kSuspect, kLost };
const char* StateName(LocalizationState state);

struct LocalizerOptions {
  bool floor_correction = true;
  bool lag_compensation = true;
  /// Turn the floor correction about this point of the robot (foot frame) instead of the head
  /// (floor_correction.h). Empty: the paper's method. Pepper's service sets its hip,
  /// kPepperHipPivotInFoot.
  std::optional<Eigen::Vector3d> tilt_pivot_in_foot;
  double stale_after_s = 0.2;     ///< a device pose older than this: lost
  double jump_position_m = 0.15;  ///< device-vs-odometry disagreement between two poses
  double jump_yaw_rad = 0.15;
  double suspect_hold_s = 1.0;       ///< how long a jump keeps the state suspect
  double robot_buffer_s = 3.0;       ///< robot samples kept
  double max_wait_s = 0.5;           ///< a device pose waiting longer for robot data is dropped
  double reanchor_distance_m = 4.0;  ///< NeedsReanchor() beyond this from the anchor
  ClockOffsetOptions clock;
  LagOptions lag;
  Status Validate() const;
};

struct FootPose {
  double robot_time = 0.0;    ///< the instant of the device pose, robot clock
  double device_stamp = 0.0;  ///< its stamp, device clock
  Eigen::Isometry3d map_T_foot = Eigen::Isometry3d::Identity();
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< map frame, metres / radians
  LocalizationState state = LocalizationState::kInitializing;
  std::string reason;
  double tilt_corrected_rad = 0.0;  ///< R_add's angle (0 with the correction off)
  /// Wheel odometry at robot_time: map_T_foot · odom_T_foot⁻¹ · odom_T_foot(now) carries the
  /// pose forward to `now` (the output lags the robot by about the encoder lag).
  Eigen::Isometry3d odom_T_foot = Eigen::Isometry3d::Identity();
};

struct LocalizerCounters {
  std::size_t device_in = 0, robot_in = 0, emitted = 0;
  std::size_t out_of_order = 0, duplicates = 0, no_robot_data = 0, jumps = 0;
};

class Localizer {
 public:
  /// `head_T_device` from the off-line calibration. Options must be valid.
  Localizer(const Eigen::Isometry3d& head_T_device, const LocalizerOptions& options = {});

  /// The alignment in use and the anchor's position in the world frame (re-anchoring hook).
  void SetMapTWorld(const Eigen::Isometry3d& map_T_world,
                    const Eigen::Vector3d& anchor_in_world = Eigen::Vector3d::Zero());
  /// A new alignment the user made (not a drift correction): the next pose starts a new
  /// track, so the step from the old alignment to the new one is not reported as a jump.
  void ResetTrack() {
    previous_.reset();
    previous_odom_T_foot_.reset();
    suspect_until_ = -1e300;
  }

  void AddRobotSample(const RobotSample& sample);
  void AddDeviceSample(const DeviceSample& sample);
  /// The foot poses whose robot data has arrived, oldest first.
  std::vector<FootPose> TakeReady();

  struct Health {
    LocalizationState state;
    std::string reason;
  };
  /// The state at robot time `now` (stale detection needs the clock, not a new message).
  Health HealthAt(double now) const;

  /// The device's horizontal distance from the anchor (m), and whether to re-anchor.
  double DistanceFromAnchor() const { return distance_from_anchor_; }
  bool NeedsReanchor() const { return distance_from_anchor_ > options_.reanchor_distance_m; }
  std::optional<double> ClockOffset() const { return clock_.Offset(); }
  std::optional<double> EncoderLag() const { return lag_.Lag(); }
  const LocalizerCounters& Counters() const { return counters_; }
  const LocalizerOptions& Options() const { return options_; }

 private:
  std::optional<RobotSample> RobotAt(double t) const;

  LocalizerOptions options_;
  Eigen::Isometry3d device_T_head_;
  Eigen::Isometry3d map_T_world_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d anchor_in_world_ = Eigen::Vector3d::Zero();
  ClockOffsetEstimator clock_;
  EncoderLagEstimator lag_;
  std::deque<RobotSample> robot_;
  std::deque<DeviceSample> pending_;
  double last_device_stamp_ = -1e300;
  double last_received_ = -1e300;
  bool last_tracking_ok_ = false;
  std::optional<FootPose> previous_;
  std::optional<Eigen::Isometry3d> previous_odom_T_foot_;
  double suspect_until_ = -1e300;
  std::string suspect_reason_;
  double distance_from_anchor_ = 0.0;
  LocalizerCounters counters_;
};

}  // namespace holonav::localization
