#pragma once
// What every global planner returns: a status with a reason (expected failures are results,
// never exceptions, as OMPL's PlannerStatus) and the path.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace holonav::nav {

enum class PlanStatus {
  kFound,
  kStartOutsideMap,
  kGoalOutsideMap,
  kStartOccupied,
  kGoalOccupied,
  kNoPath,
  kTimeout
};
const char* PlanStatusName(PlanStatus status);

struct Plan {
  PlanStatus status = PlanStatus::kNoPath;
  std::string reason;                 ///< empty when found
  std::vector<Eigen::Vector2d> path;  ///< map frame (metres), start first
  double length = 0.0;                ///< of `path`, metres
  double raw_length = 0.0;            ///< before smoothing (grid planner: the lattice optimum)
  double plan_ms = 0.0;
  bool found() const { return status == PlanStatus::kFound; }
};

double PathLength(const std::vector<Eigen::Vector2d>& path);

}  // namespace holonav::nav
