#pragma once
// Grid planner: A* (Dijkstra with heuristic_weight 0) on the costmap, 8-connected, no corner
// cutting (a diagonal step needs both side cells traversable), cost-aware: a step of length l
// into a cell of cost c costs l (1 + cost_weight c / 252), so paths keep clear of walls where
// the inflation says so. The octile heuristic is admissible and consistent, so the lattice path
// is optimal for that cost. Costs are summed in fixed point (exact ties, broken towards the
// goal). Where every step of a length costs the same (all of the map with cost_weight 0, the
// cost-0 space away from walls otherwise) the search runs over jump points instead of
// neighbours (Jump Point Search): the same optimum, far fewer cells expanded. Cost-aware plans
// also bound the heuristic with landmarks (ALT), which see the detours around walls. The path is
// then smoothed by string pulling: a waypoint is dropped when the straight segment that replaces it
// crosses only traversable cells no costlier than the ones it replaces, so the smoothed path never
// leaves free space and is never longer. Buffers are reused between queries (generation stamps: no
// per-query map-sized allocation); the jump points' bitmaps are rebuilt only when the costmap
// changes.

#include <cstdint>
#include <vector>

#include "costmap/costmap.h"
#include "planning/landmarks.h"
#include "planning/plan.h"
#include "planning/run_bits.h"

namespace holonav::nav {

struct GridPlannerOptions {
  /// 0: shortest path; larger: more clearance. At most 100: a path's cost is summed in 64-bit
  /// fixed point (grid_planner.cc); at 100 a step costs at most 6.2e11 units and a path has
  /// fewer steps than the map has cells, so maps up to 29 M cells (5400 x 5400) cannot overflow.
  double cost_weight = 3.0;
  double heuristic_weight = 1.0;  ///< 1: A*; 0: Dijkstra (NavFn)
  bool smooth = true;
  /// Search over jump points (Jump Point Search) where every step of a length costs the same
  /// (everywhere with cost_weight 0; in cost-0 space away from the inflation otherwise) and
  /// cell by cell elsewhere: the same optimal cost, far fewer cells expanded. false: plain A*.
  bool jump_points = true;
  /// Cost-aware plans (cost_weight > 0): the heuristic also takes the lower bounds of this many
  /// landmarks (ALT, planning/landmarks.h), which see detours around walls; 0: octile only.
  /// Costs count cells x landmarks x 4 bytes and landmarks + 1 floods of the map at the first
  /// plan and after each change of the costmap (4 on the 1.7 M-cell warehouse: 27 MB, 0.9 s).
  int landmarks = 4;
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
  /// The cost the last plan found minimised, in cells: its lattice steps' lengths, each
  /// weighted by 1 + cost_weight c / 252 (after a plan that was not found: meaningless).
  double LastCost() const;

 private:
  bool LineTraversable(const Cell& a, const Cell& b, std::uint8_t max_cost) const;
  std::vector<Cell> Smooth(const std::vector<Cell>& cells) const;

  std::uint32_t Index(int x, int y) const {
    return static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(width_) +
           static_cast<std::uint32_t>(x);
  }
  // The search: BeginSearch, then one of the two; the path is the parent_ chain from the goal.
  void BeginSearch(const Cell& start, const Cell& goal);
  bool SearchNeighbours();  ///< A* over the eight neighbours
  bool SearchJumpPoints();  ///< A* over jump points, step by step where costs differ
  void ExpandNeighbours(std::uint32_t current);
  std::uint64_t Heuristic(int x, int y) const;
  void Push(std::uint64_t f, std::uint64_t h, std::uint32_t index);
  bool PopOpen(std::uint32_t* index);  ///< the next cell to expand, now closed
  void Relax(std::uint32_t from, int x, int y, std::uint64_t step);  ///< to cell (x, y)
  /// Inside and traversable (the casts fold the four bounds checks into two).
  bool Free(int x, int y) const {
    return static_cast<unsigned>(x) < static_cast<unsigned>(width_) &&
           static_cast<unsigned>(y) < static_cast<unsigned>(height_) &&
           cost_[Index(x, y)] < kInscribedCost;
  }
  int JumpDiagonal(int x, int y, int dx, int dy) const;  ///< steps to the jump point; 0: none

  struct OpenCell {
    std::uint64_t f;  ///< g + h, fixed-point cells (grid_planner.cc)
    std::uint64_t h;
    std::uint32_t index;
  };
  static bool ExpandsLater(const OpenCell& a, const OpenCell& b);

  const Costmap& costmap_;
  GridPlannerOptions options_;
  int width_, height_;                  ///< the costmap's, fixed
  const std::uint8_t* cost_ = nullptr;  ///< the costmap's cells, read at each search
  std::uint64_t step_units_[2][256];    ///< [diagonal][cell cost]: a step's cost, fixed point
  std::vector<std::uint64_t> g_;        ///< fixed point; valid where stamp_ says open or closed
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> stamp_;  ///< 2·generation: open; 2·generation + 1: expanded
  std::uint32_t generation_ = 0, open_ = 0, closed_ = 0;  ///< this search's stamps
  Cell goal_{0, 0};
  std::uint32_t goal_index_ = 0;
  std::vector<OpenCell> heap_;
  RunBits runs_;         ///< jump point search's straight runs, rebuilt when the costmap changes
  Landmarks landmarks_;  ///< the cost-aware heuristic's landmarks, likewise
  std::size_t expanded_ = 0;
};

}  // namespace holonav::nav
