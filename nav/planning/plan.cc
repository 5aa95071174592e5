#include "planning/plan.h"

namespace holonav::nav {

const char* PlanStatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kFound:
      return "found";
    case PlanStatus::kStartOutsideMap:
      return "start outside the map";
    case PlanStatus::kGoalOutsideMap:
      return "goal outside the map";
    case PlanStatus::kStartOccupied:
      return "start in an obstacle";
    case PlanStatus::kGoalOccupied:
      return "goal in an obstacle";
    case PlanStatus::kNoPath:
      return "no path";
    case PlanStatus::kTimeout:
      return "time-out";
  }
  return "no path";
}

double PathLength(const std::vector<Eigen::Vector2d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace holonav::nav
