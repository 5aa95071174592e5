#include "service/navigator.h"

#include <cmath>

namespace holonav::service {

Navigator::Navigator(const nav::OccupancyGrid& map, const nav::CostmapOptions& costmap,
                     const nav::DwaOptions& dwa)
    : map_(map),
      dwa_options_(dwa),
      costmap_(std::make_unique<nav::Costmap>(map, costmap)),
      planner_(std::make_unique<nav::GridPlanner>(*costmap_)),
      dwa_(std::make_unique<nav::DwaController>(*costmap_, dwa)) {}

Status Navigator::CheckGoal(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return Status::Failure("the goal must be finite");
  const auto cell = map_.CellAt(x, y);
  if (!cell) return Status::Failure("the goal is outside the floor map");
  if (!costmap_->Traversable(*cell))
    return Status::Failure("the goal is in an obstacle (or too close to one for the robot)");
  return Status::Ok();
}

Result<nav::Plan> Navigator::Start(const Eigen::Vector2d& start, const Eigen::Vector3d& goal) {
  nav::Plan plan = planner_->PlanPath(start, goal.head<2>());
  if (!plan.found()) return Error{plan.reason};
  dwa_ = std::make_unique<nav::DwaController>(*costmap_, dwa_options_);
  dwa_->SetPath(plan.path, goal.z());
  goal_ = goal;
  path_ = plan.path;
  return plan;
}

Navigator::Cycle Navigator::Step(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity) {
  Cycle cycle;
  cycle.command = dwa_->Compute(pose, velocity, true);
  switch (cycle.command.status) {
    case nav::DwaCommand::Status::kGoalReached:
      cycle.kind = Cycle::Kind::kGoalReached;
      cycle.reason = "goal reached";
      break;
    case nav::DwaCommand::Status::kBlocked: {
      const nav::Plan plan = planner_->PlanPath(pose.head<2>(), goal_.head<2>());
      if (plan.found()) {
        dwa_->SetPath(plan.path, goal_.z());
        path_ = plan.path;
        cycle.replanned = true;
        cycle.kind = Cycle::Kind::kWait;  // moves again next cycle on the new path
      } else {
        cycle.kind = Cycle::Kind::kBlocked;
        cycle.reason = "blocked: " + plan.reason;
      }
      break;
    }
    case nav::DwaCommand::Status::kMoving:
      cycle.kind = Cycle::Kind::kMove;
      break;
    case nav::DwaCommand::Status::kStopped:
      cycle.kind = Cycle::Kind::kWait;
      break;
  }
  return cycle;
}

}  // namespace holonav::service
