#pragma once
// A localization stream made without the simulator (issue 16: estimators tested on inputs made
// differently): an analytic head shake on a kinematic chain of its own, sampled the way another
// recorder would. Nothing here uses sdk/sim: the head's pose is
//   foot_T_head(t) = Translation(0, 0, neck_height_m) · Rz(yaw(t)) · Ry(pitch(t))
// with yaw and pitch sums of sines whose frequencies, amplitudes and phases come from the seed;
// the device is rigidly mounted (head_T_device from the seed too). The foot stands still or
// drives a slow arc. The device reports at device_rate_hz with Gaussian position/rotation noise,
// its own clock (offset), and a transport latency with jitter; the encoders report the head's
// angles `encoder_lag_s` late, with noise, at encoder_rate_hz.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "localization/localizer.h"
#include "localization/stream_records.h"

namespace holonav::testing {

struct ShakeStreamOptions {
  double seconds = 20.0;
  double encoder_lag_s = 0.080;
  double device_rate_hz = 45.0;
  double encoder_rate_hz = 80.0;
  double device_position_noise_m = 0.002;
  double device_rotation_noise_rad = 0.002;
  double encoder_noise_rad = 0.002;
  double clock_offset_s = -73.25;  ///< device clock - robot clock
  double latency_s = 0.045;        ///< mean transport delay
  double latency_jitter_s = 0.008;
  double neck_height_m = 1.15;
  double shake_scale = 1.0;  ///< amplitudes (up to ±0.9 rad yaw, ±0.4 rad pitch) times this
  bool drive = false;        ///< the foot drives a slow arc (0.25 m/s, 0.1 rad/s)
  std::uint64_t seed = 1;
};

struct ShakeStream {
  Eigen::Isometry3d head_T_device = Eigen::Isometry3d::Identity();
  /// Both kinds of sample in arrival order (robot clock).
  std::vector<localization::DeviceSample> device;
  std::vector<localization::RobotSample> robot;
  /// The true map_T_foot at each device sample's instant (robot clock), same order as `device`.
  std::vector<Eigen::Isometry3d> true_map_T_foot;
  std::vector<double> true_robot_time;
};

/// map_T_world is the identity (the world frame is the map's).
ShakeStream MakeShakeStream(const ShakeStreamOptions& options);

/// The localizer's poses on a stream, each scored against the truth at its instant.
struct ShakeScore {
  std::vector<double> robot_time, position_m, heading_rad;  ///< per emitted pose
  std::vector<localization::LocalizationState> state;
  std::optional<double> lag_s;
  std::size_t lag_measurements = 0;
  /// The lag and its standard deviation just after the first window was measured.
  std::optional<double> first_window_lag_s;
  double first_window_sigma_s = INFINITY;
};
ShakeScore LocalizeShake(const ShakeStream& stream, const localization::LocalizerOptions& options);

}  // namespace holonav::testing
