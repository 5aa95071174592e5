#pragma once
// The Dynamic Window Approach (Fox, Burgard, Thrun 1997) for Pepper's holonomic base.
// Every control cycle: sample (vx, vy, wz) in the window reachable within one control period
// under the acceleration limits (and inside the velocity limits), roll each sample forward
// at constant velocity for sim_time_s, drop those that enter an inscribed or lethal cell before
// the base could stop (braking at linear_accel, plus stop_margin_m: Fox et al.'s admissible
// velocities; the roll-out then ends where it would touch), and score the rest (lower is better):
//   path_weight * distance of the end point to the global path
//   + goal_weight * distance of the end point to the local goal (lookahead_m along the path)
//   + obstacle_weight * (the highest cost crossed - the highest the global path crosses) / 252
//   + heading_weight * |heading at the end - the wanted heading| (the path direction; the
//     goal's heading near the goal)
// Stops at once when localization is not ok; reports blocked (so the caller replans) when no
// sample is collision-free; reports reached within the goal tolerances.
// Units: metres, radians, seconds; poses in the map frame, velocities in the robot frame.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "costmap/costmap.h"

namespace holonav::nav {

struct DwaOptions {
  int vx_samples = 20, vy_samples = 10, wz_samples = 20;
  double sim_time_s = 1.5;
  double sim_step_s = 0.1;
  double control_period_s = 0.1;  ///< the loop runs at 10 Hz
  double max_speed = 0.35;        ///< |(vx, vy)|, m/s (Pepper's default)
  double min_vx = -0.1;           ///< a little backwards is allowed
  double max_vy = 0.25;
  double max_wz = 1.0;          ///< rad/s
  double linear_accel = 0.3;    ///< m/s^2
  double angular_accel = 0.75;  ///< rad/s^2
  double path_weight = 1.0;
  double goal_weight = 1.5;
  double obstacle_weight = 0.3;
  double heading_weight = 0.3;
  double lookahead_m = 1.0;
  /// A roll-out that touches an obstacle is admissible when the base, braking at
  /// linear_accel, stops at least this far before it.
  double stop_margin_m = 0.05;
  double goal_tolerance_m = 0.10;
  double goal_tolerance_rad = 0.10;
  Status Validate() const;
};

struct DwaCommand {
  enum class Status { kMoving, kGoalReached, kBlocked, kStopped };
  Status status = Status::kStopped;
  double vx = 0.0, vy = 0.0, wz = 0.0;
  std::string reason;
  int evaluated = 0;  ///< samples rolled out this cycle
};

class DwaController {
 public:
  DwaController(const Costmap& costmap, const DwaOptions& options = {});
  /// A new global path (map frame) and the heading wanted at its end.
  void SetPath(const std::vector<Eigen::Vector2d>& path, double goal_yaw);
  /// One control cycle. `pose` (x, y, yaw) in the map, `velocity` (vx, vy, wz) robot frame.
  DwaCommand Compute(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity,
                     bool localization_ok);

 private:
  std::uint8_t CostAt(double x, double y) const;
  double DistanceToPath(const Eigen::Vector2d& p, std::size_t from, std::size_t to) const;

  const Costmap& costmap_;
  DwaOptions options_;
  std::vector<Eigen::Vector2d> path_;
  double goal_yaw_ = 0.0;
  std::size_t progress_ = 0;  ///< index of the path segment nearest the robot so far
  bool axis_aligned_ = true;  ///< the map's origin has no yaw: cheap cell lookups
};

}  // namespace holonav::nav
