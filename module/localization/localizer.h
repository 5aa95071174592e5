#pragma once
// The on-line localization of the robot's foot (method.md §1, §3), one device pose at a time:
//   map_T_foot = map_T_world · world_T_device · device_T_head · head_T_foot
// with head_T_foot from the joint encoders interpolated at the device pose's instant (never
// "the latest"), the floor correction R_add of §3, and the encoder lag compensated.
//   - Time: device stamps are mapped onto the robot clock (ClockOffsetEstimator); the encoders
//     are read `lag` later (EncoderLagEstimator), odometry at the instant itself. A device pose
//     waits until the robot samples cover the instant it needs (so the output lags the input
//     by about the encoder lag), and is dropped when they never will.
//   - Start-up: a pose is `initializing` until the clock offset is backed by enough stamps and
//     the encoder lag is known well enough for the head's current motion: a lag error δ moves
//     head_T_foot by δ times its rate of change, so the pose waits while 3·σ_lag times the
//     head's angular speed relative to the foot (encoders, ±kSpeedSpan about the joints'
//     instant: a pose waits that much longer for them) exceeds max_lag_error_rad, or 3·σ_lag
//     times the foot's speed in the head frame exceeds max_lag_error_m. When 3σ_lag is longer
//     than that span (the prior, before a window is measured), first order is no bound: at the
//     end of a swing the speed is zero and the move over ±3σ is not, so the pose waits while
//     head_T_foot at any instant within ±3σ_lag (every kSpeedSpan; past the newest encoders,
//     their last speed carries on) is farther than those limits. A still head needs no lag;
//     a shaking one needs it measured (σ_lag from EncoderLagEstimator, which starts from the prior;
//     with no estimate at all, 3σ is the whole search range, lag.max_lag_s - lag.min_lag_s).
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
  /// Start-up (header): the most a 3σ lag error may move the foot, and turn it: half the
  /// localization target (2 cm), and 1.15° of its 2° (the device's own heading noise and the
  /// floor correction's residual take the rest).
  double max_lag_error_m = 0.01;
  double max_lag_error_rad = 0.02;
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

/// Half the span over which the start-up check takes the head's speed (s).
inline constexpr double kSpeedSpan = 0.05;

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

  /// A new mount (a calibration just solved): the next pose starts a new track; the clock
  /// offset and the encoder lag, which do not depend on the mount, are kept.
  void SetHeadTDevice(const Eigen::Isometry3d& head_T_device) {
    device_T_head_ = head_T_device.inverse(Eigen::Isometry);
    ResetTrack();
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
  /// The lag's standard deviation (s) at robot time `now` (infinite with no estimate).
  double EncoderLagSigma(double now) const { return lag_.LagSigma(now); }
  /// Lag windows measured (0: the lag in use is the prior).
  std::size_t LagMeasurements() const { return lag_.Measurements(); }
  const LocalizerCounters& Counters() const { return counters_; }
  const LocalizerOptions& Options() const { return options_; }

 private:
  std::optional<RobotSample> RobotAt(double t) const;
  /// The base's yaw rate (rad/s, wheel odometry) over the 50 ms up to robot time t (0 without
  /// odometry there).
  double BaseYawRate(double t) const;
  /// Why a pose at robot time t (joints read at t_joints) is still initializing; empty: it is
  /// not (header: Start-up).
  std::string InitializingReason(double t, double t_joints) const;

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
