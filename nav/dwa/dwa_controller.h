#pragma once
// The Dynamic Window Approach (Fox, Burgard, Thrun 1997) for Pepper's holonomic base.
// Every control cycle: sample (vx, vy, wz) in the window reachable within one control period
// under the acceleration limits (and inside the velocity limits), roll each sample forward
// at constant velocity for sim_time_s, drop those that touch an obstacle before the base could
// stop (braking at linear_accel, plus stop_margin_m: Fox et al.'s admissible velocities; the
// roll-out then ends where it would touch), and score the rest (lower is better). A roll-out
// touches where its centre comes nearer than robot_radius_m + clearance_m to an obstacle cell's
// square (Costmap::ClearanceAt), or enters unknown space when that is not an obstacle:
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
#include <utility>
#include <vector>

#include "costmap/costmap.h"

namespace holonav::nav {

struct DwaOptions {
  /// Samples across the dynamic window. Nav2 DWB's defaults (20, 5, 20) halve the cost (the
  /// warehouse's control cycle 1.1 ms at the p95, not 2.1), but in the demo's hardest crossing
  /// (seed 17: a person who stopped, two pacing within a metre) 4 of 8 runs ended "blocked" or
  /// unfinished with them, none of 8 with these (docs/benchmarks.md, session 14).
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
  /// The base's footprint, a circle (Pepper's base: 0.25 m, the simulated base's collision
  /// circle). The check is on the obstacle cells' squares, not on the costmap's inscribed cells:
  /// those are measured between cell centres, which on willow's 0.10 m cells lets the base come
  /// up to 0.14 m nearer a wall than the costmap's radius (0.35 m with padding): 0.21 m, and
  /// touches, in the demo with obstacles.
  double robot_radius_m = 0.25;
  /// Kept clear beyond robot_radius_m, for the localized pose's error (1-3 cm). The costmap's
  /// inflation radius must be at least robot_radius_m + clearance_m (ClearanceAt is capped
  /// there; above it every motion would be blocked).
  double clearance_m = 0.03;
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
  /// What the base's sensors see now (map frame: the base lasers' latest returns), which the
  /// footprint must keep robot_radius_m + clearance_m from as well, whatever the costmap says.
  /// Placed by the same localized pose as the robot, they stay right relative to it when that
  /// pose is off, where the map's walls do not (a pose 8 cm off puts every wall 8 cm off, and
  /// the live layer takes returns near the map's walls for the walls). Empty: none.
  void SetSensedPoints(std::vector<Eigen::Vector2d> points_in_map);
  /// One control cycle. `pose` (x, y, yaw) in the map, `velocity` (vx, vy, wz) robot frame.
  DwaCommand Compute(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity,
                     bool localization_ok);

 private:
  std::uint8_t CostAt(double x, double y) const;
  /// Whether a roll-out's centre at (x, y), where the cost is `cost`, touches an obstacle:
  /// nearer than `floor_m` to an obstacle cell's square, lethal, or unknown; or nearer than
  /// `sensed_floor_m` to a sensed point.
  bool Touches(double x, double y, std::uint8_t cost, double floor_m, double sensed_floor_m) const;
  /// The sensed points near `robot` into sensed_grid_ (nothing to check: an empty grid).
  void BuildSensedGrid(const Eigen::Vector2d& robot);
  /// A lower bound (m) on the distance from (x, y) to the nearest sensed point; infinity where
  /// none is near enough to matter this cycle.
  double SensedDistance(double x, double y) const;
  double DistanceToPath(const Eigen::Vector2d& p, std::size_t from, std::size_t to) const;

  const Costmap& costmap_;
  DwaOptions options_;
  std::vector<Eigen::Vector2d> path_;
  double goal_yaw_ = 0.0;
  std::size_t progress_ = 0;  ///< index of the path segment nearest the robot so far
  bool axis_aligned_ = true;  ///< the map's origin has no yaw: cheap cell lookups
  double cells_per_m_ = 1.0;  ///< 1 / the map's resolution
  /// A free cell (cost 0: its centre beyond the inflation radius) is clear for the robot's
  /// footprint wherever in the cell the centre is: skip ClearanceAt there.
  bool free_is_clear_ = false;
  std::vector<Eigen::Vector2d> sensed_;
  /// This cycle's distances to the sensed points on a square grid about the robot (2 cm cells
  /// of a lattice fixed in the map frame, out to where a roll-out can reach): distance between
  /// the cell's centre and the nearest point's cell's less a cell's diagonal (a lower bound for
  /// any two points in the two cells), in metres.
  struct SensedGrid {
    Eigen::Vector2d corner = Eigen::Vector2d::Zero();  ///< map frame, lower left
    double resolution = 0.02;
    double cells_per_m = 50.0;  ///< 1 / resolution
    int size = 0;               ///< cells per side; 0: no point near
    std::vector<float> distance_m;
  } sensed_grid_;
};

}  // namespace holonav::nav
