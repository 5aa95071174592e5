#include "planning/ompl_planner.h"

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

namespace holonav::nav {

namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* OmplPlannerName(OmplPlannerType type) {
  switch (type) {
    case OmplPlannerType::kRRTConnect:
      return "ompl-rrtconnect";
    case OmplPlannerType::kRRTStar:
      return "ompl-rrtstar";
    case OmplPlannerType::kInformedRRTStar:
      return "ompl-informedrrtstar";
    case OmplPlannerType::kPRMStar:
      return "ompl-prmstar";
    case OmplPlannerType::kBITStar:
      return "ompl-bitstar";
  }
  return "ompl-rrtconnect";
}

std::optional<OmplPlannerType> OmplPlannerFromName(const std::string& name) {
  for (auto t :
       {OmplPlannerType::kRRTConnect, OmplPlannerType::kRRTStar, OmplPlannerType::kInformedRRTStar,
        OmplPlannerType::kPRMStar, OmplPlannerType::kBITStar}) {
    if (name == OmplPlannerName(t)) return t;
  }
  return std::nullopt;
}

namespace {

/// OMPL motion validation with the exact traversal.
class CostmapMotionValidator : public ob::MotionValidator {
 public:
  CostmapMotionValidator(const ob::SpaceInformationPtr& si, const Costmap& costmap)
      : ob::MotionValidator(si), costmap_(costmap) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const auto* a = s1->as<ob::RealVectorStateSpace::StateType>();
    const auto* b = s2->as<ob::RealVectorStateSpace::StateType>();
    const bool valid =
        SegmentTraversable(costmap_, {a->values[0], a->values[1]}, {b->values[0], b->values[1]});
    valid ? ++valid_ : ++invalid_;
    return valid;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    // The last valid point: bisect along the segment (OMPL only needs a conservative answer).
    const auto* a = s1->as<ob::RealVectorStateSpace::StateType>();
    const auto* b = s2->as<ob::RealVectorStateSpace::StateType>();
    const Eigen::Vector2d pa(a->values[0], a->values[1]), pb(b->values[0], b->values[1]);
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 20; ++i) {
      const double mid = 0.5 * (lo + hi);
      (SegmentTraversable(costmap_, pa, pa + mid * (pb - pa)) ? lo : hi) = mid;
    }
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
    last_valid.second = lo;
    return false;
  }

 private:
  const Costmap& costmap_;
};

}  // namespace

namespace {

double Millis(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

ob::PlannerPtr MakePlanner(OmplPlannerType type, const ob::SpaceInformationPtr& si) {
  switch (type) {
    case OmplPlannerType::kRRTConnect:
      return std::make_shared<og::RRTConnect>(si);
    case OmplPlannerType::kRRTStar:
      return std::make_shared<og::RRTstar>(si);
    case OmplPlannerType::kInformedRRTStar:
      return std::make_shared<og::InformedRRTstar>(si);
    case OmplPlannerType::kPRMStar:
      return std::make_shared<og::PRMstar>(si);
    case OmplPlannerType::kBITStar:
      return std::make_shared<og::BITstar>(si);
  }
  return std::make_shared<og::RRTConnect>(si);
}

std::vector<Eigen::Vector2d> ToPoints(const og::PathGeometric& path) {
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* s = path.getState(i)->as<ob::RealVectorStateSpace::StateType>();
    points.emplace_back(s->values[0], s->values[1]);
  }
  return points;
}

bool PathTraversable(const Costmap& costmap, const std::vector<Eigen::Vector2d>& path) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!SegmentTraversable(costmap, path[i - 1], path[i])) return false;
  }
  return true;
}

}  // namespace

Plan PlanWithOmpl(const Costmap& costmap, OmplPlannerType type, const Eigen::Vector2d& start,
                  const Eigen::Vector2d& goal, const OmplPlanOptions& options) {
  const auto begin = std::chrono::steady_clock::now();
  static std::once_flag once;
  std::call_once(once, [&] {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(options.seed);
  });
  Plan plan;
  const OccupancyGrid& map = costmap.Map();
  auto fail = [&](PlanStatus status, const std::string& reason) {
    plan.status = status;
    plan.reason = reason;
    plan.plan_ms = Millis(begin);
    return plan;
  };
  const auto start_cell = map.CellAt(start.x(), start.y());
  if (!start_cell) return fail(PlanStatus::kStartOutsideMap, "the start is outside the map");
  const auto goal_cell = map.CellAt(goal.x(), goal.y());
  if (!goal_cell) return fail(PlanStatus::kGoalOutsideMap, "the goal is outside the map");
  if (!costmap.Traversable(*start_cell))
    return fail(PlanStatus::kStartOccupied, "the start is in an obstacle");
  if (!costmap.Traversable(*goal_cell))
    return fail(PlanStatus::kGoalOccupied, "the goal is in an obstacle");

  // The bounding box of the map in the map frame (the grid may be rotated by its origin yaw).
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const Cell& c : {Cell{0, 0}, Cell{map.width - 1, 0}, Cell{0, map.height - 1},
                        Cell{map.width - 1, map.height - 1}}) {
    const Eigen::Vector2d p = map.CellCenter(c);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (int i = 0; i < 2; ++i) {
    bounds.setLow(i, lo[i]);
    bounds.setHigh(i, hi[i] + 1e-9);
  }
  space->setBounds(bounds);
  og::SimpleSetup setup(space);
  setup.setStateValidityChecker([&costmap](const ob::State* state) {
    const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    const auto cell = costmap.Map().CellAt(s->values[0], s->values[1]);
    return cell && costmap.Traversable(*cell);
  });
  // Motions are checked exactly, cell by cell (finer than any sampling resolution).
  setup.getSpaceInformation()->setStateValidityCheckingResolution(0.5 * map.resolution /
                                                                  space->getMaximumExtent());
  setup.getSpaceInformation()->setMotionValidator(
      std::make_shared<CostmapMotionValidator>(setup.getSpaceInformation(), costmap));
  ob::ScopedState<> from(space), to(space);
  from[0] = start.x();
  from[1] = start.y();
  to[0] = goal.x();
  to[1] = goal.y();
  setup.setStartAndGoalStates(from, to);
  auto objective =
      std::make_shared<ob::PathLengthOptimizationObjective>(setup.getSpaceInformation());
  if (options.length_threshold_m)
    objective->setCostThreshold(ob::Cost(*options.length_threshold_m));
  setup.setOptimizationObjective(objective);
  setup.setPlanner(MakePlanner(type, setup.getSpaceInformation()));
  const ob::PlannerStatus status = setup.solve(options.time_limit_s);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    return fail(PlanStatus::kTimeout,
                std::string(OmplPlannerName(type)) + " found no path within " +
                    std::to_string(options.time_limit_s) + " s (" + status.asString() + ")");
  }
  og::PathGeometric solution = setup.getSolutionPath();
  std::vector<Eigen::Vector2d> raw = ToPoints(solution);
  plan.raw_length = PathLength(raw);
  plan.path = raw;
  if (options.simplify) {
    og::PathSimplifier simplifier(setup.getSpaceInformation());
    simplifier.simplifyMax(solution);
    std::vector<Eigen::Vector2d> simplified = ToPoints(solution);
    if (PathTraversable(costmap, simplified) && PathLength(simplified) <= plan.raw_length + 1e-9) {
      plan.path = simplified;
    }
  }
  if (!PathTraversable(costmap, plan.path)) {
    return fail(PlanStatus::kNoPath, "the planner's path crosses a cell the costmap forbids");
  }
  plan.status = PlanStatus::kFound;
  plan.length = PathLength(plan.path);
  plan.plan_ms = Millis(begin);
  return plan;
}

}  // namespace holonav::nav
