#pragma once
// Grid planner: A* (Dijkstra with heuristic_weight 0) on the costmap, 8-connected, no corner
// cutting (a diagonal step needs both side cells traversable), cost-aware: a step of length l
// into a cell of cost c costs l (1 + cost_weight c / 252), so paths keep clear of walls where
// the inflation says so. The octile heuristic is admissible and consistent, so the lattice path
// is optimal for that cost. The path is then smoothed by string pulling: a waypoint is dropped
// when the straight segment that replaces it crosses only traversable cells no costlier than
// the ones it replaces, so the smoothed path never leaves free space and is never longer.
// Buffers are reused between queries (generation stamps: no per-query map-sized allocation).

#include <cstdint>
#include <vector>

#include "costmap/costmap.h"
#include "planning/plan.h"

namespace holonav::nav {

struct GridPlannerOptions {
  double cost_weight = 3.0;       ///< 0: shortest path; larger: more clearance
  double heuristic_weight = 1.0;  ///< 1: A*; 0: Dijkstra (NavFn)
  bool smooth = true;
};

class GridPlanner {
 public:
  GridPlanner(const Costmap& costmap, const GridPlannerOptions& options = {});
  /// Start and goal in map metres.
  Plan PlanPath(const Eigen::Vector2d& start, const Eigen::Vector2d& goal);
  /// Start and goal as cells (MovingAI); the path is in cell coordinates (cell centres at
  /// integer + 0.5 in metres for a resolution-1 map).
  Plan PlanCells(const Cell& start, const Cell& goal);
  std::size_t Expanded() const { return expanded_; }

 private:
  bool LineTraversable(const Cell& a, const Cell& b, std::uint8_t max_cost) const;
  std::vector<Cell> Smooth(const std::vector<Cell>& cells) const;

  struct OpenCell {
    std::uint64_t f;  ///< g + h, fixed-point cells (grid_planner.cc)
    std::uint64_t h;
    std::uint32_t index;
  };
  static bool ExpandsLater(const OpenCell& a, const OpenCell& b);

  const Costmap& costmap_;
  GridPlannerOptions options_;
  std::uint64_t step_units_[2][256];  ///< [diagonal][cell cost]: a step's cost, fixed point
  std::vector<std::uint64_t> g_;      ///< fixed point; valid where stamp_ says open or closed
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> stamp_;  ///< 2·generation: open; 2·generation + 1: expanded
  std::uint32_t generation_ = 0;
  std::vector<OpenCell> heap_;
  std::size_t expanded_ = 0;
};

}  // namespace holonav::nav
