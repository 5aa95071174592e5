#pragma once
// Sampling-based global planners from OMPL on the same costmap: RRTConnect, RRT*, Informed
// RRT*, PRM*, BIT* in a 2D state space (map metres), minimising path length. A state is valid
// when the robot's centre may be there (cost below inscribed); a motion is valid when every cell
// it passes through is (SegmentTraversable: exact, so finer than any sampling resolution). The
// solution is simplified (PathSimplifier) and then re-checked against the costmap; a simplified
// path that fails the check is dropped for the unsimplified one.
// Expected failures (start/goal invalid, no solution in time) come back as a PlanStatus.

#include <optional>
#include <string>

#include "costmap/costmap.h"
#include "planning/plan.h"
#include "planning/segment.h"

namespace holonav::nav {

enum class OmplPlannerType { kRRTConnect, kRRTStar, kInformedRRTStar, kPRMStar, kBITStar };

/// "ompl-rrtconnect", "ompl-rrtstar", "ompl-informedrrtstar", "ompl-prmstar", "ompl-bitstar".
const char* OmplPlannerName(OmplPlannerType type);
std::optional<OmplPlannerType> OmplPlannerFromName(const std::string& name);

struct OmplPlanOptions {
  double time_limit_s = 1.0;
  /// Optimising planners stop as soon as a path this short is found (none: use the time).
  std::optional<double> length_threshold_m;
  bool simplify = true;
  unsigned seed = 1;  ///< OMPL's RNG seed (set once per process by OMPL's rules)
};

Plan PlanWithOmpl(const Costmap& costmap, OmplPlannerType type, const Eigen::Vector2d& start,
                  const Eigen::Vector2d& goal, const OmplPlanOptions& options = {});

}  // namespace holonav::nav
