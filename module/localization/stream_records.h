#pragma once
// The two kinds of sample the on-line localization consumes, as they arrive (method.md §1).
// Plain data; the JSON Lines codec is in io/stream_json.h.

#include <Eigen/Geometry>

namespace holonav::localization {

/// One device pose. `stamp` is on the device's clock; `received` on the robot's clock.
struct DeviceSample {
  double stamp = 0.0;
  double received = 0.0;
  Eigen::Isometry3d world_T_device = Eigen::Isometry3d::Identity();
  bool tracking_ok = true;
};

/// One robot sample on the robot's clock: what the joint encoders say (with their lag) and
/// the wheel odometry.
struct RobotSample {
  double stamp = 0.0;
  Eigen::Isometry3d head_T_foot = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d odom_T_foot = Eigen::Isometry3d::Identity();
};

}  // namespace holonav::localization
