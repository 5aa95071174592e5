#pragma once
// The navigator: the global plan on the floor map's costmap (grid planner: jump points and
// landmarks, nav/planning/) and the local planner that drives it (DWA, nav/dwa/), one goal at
// a time. The service decides when to navigate (localization ok, not calibrating); the
// navigator decides how.
// Not thread-safe: its owner serialises calls (the service holds its lock around them).

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "common/result.h"
#include "costmap/costmap.h"
#include "dwa/dwa_controller.h"
#include "map/occupancy_grid.h"
#include "planning/grid_planner.h"

namespace holonav::service {

class Navigator {
 public:
  /// `map` outlives the navigator.
  Navigator(const nav::OccupancyGrid& map, const nav::CostmapOptions& costmap,
            const nav::DwaOptions& dwa);

  const nav::Costmap& CostmapInUse() const { return *costmap_; }
  /// Is (x, y) (map metres) a goal the robot can stand on? The reason when not.
  Status CheckGoal(double x, double y) const;

  /// Plans from `start` (map x, y) to `goal` (x, y, final yaw) and hands the path to a fresh
  /// local planner. Error: the planner's reason (no path).
  Result<nav::Plan> Start(const Eigen::Vector2d& start, const Eigen::Vector3d& goal);

  /// What one control cycle decided.
  struct Cycle {
    enum class Kind {
      kMove,         ///< send `command`
      kWait,         ///< stop this cycle (DWA stopped, or a new plan starts next cycle)
      kGoalReached,  ///< within tolerance: done
      kBlocked,      ///< no path any more: done, `reason` says why
    } kind = Kind::kWait;
    nav::DwaCommand command;
    std::string reason;
    bool replanned = false;  ///< Path() changed this cycle
  };
  /// One control cycle at `pose` (map x, y, yaw) with the base's `velocity` (vx, vy, wz, robot
  /// frame). When DWA finds every trajectory blocked, it plans again from here.
  Cycle Step(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity);

  /// The global path in use (map frame).
  const std::vector<Eigen::Vector2d>& Path() const { return path_; }

 private:
  const nav::OccupancyGrid& map_;
  nav::DwaOptions dwa_options_;
  std::unique_ptr<nav::Costmap> costmap_;
  std::unique_ptr<nav::GridPlanner> planner_;
  std::unique_ptr<nav::DwaController> dwa_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> path_;
};

}  // namespace holonav::service
