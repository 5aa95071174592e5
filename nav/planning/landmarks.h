#pragma once
// Landmark lower bounds for A* (ALT: Goldberg and Harrelson, "Computing the shortest path: A*
// search meets graph theory", SODA 2005). Exact distances from a few landmark cells give, by
// the triangle inequality, |d(L, g) - d(L, n)| <= d(n, g): a heuristic that sees the detours
// around walls that the octile distance cannot. The planner's step costs are not symmetric (a
// step costs by the cell it enters), so the landmark distances use a symmetric metric that
// never exceeds them: a step between a and b costs min(cost(a -> b), cost(b -> a)), rounded
// down to 2^-12 cells. Distances in that metric are a metric themselves, so the bound is
// admissible and consistent for the planner's costs, and A* stays optimal.
//
// The distances are those of the costmap's static and run-time layers (Costmap::StaticData),
// never its live layer: a live obstacle only raises costs, so a distance without it never
// exceeds the distance with it and the bound stays admissible and consistent while people and
// boxes come and go; no rebuild is needed when the live layer changes (nor when it clears).
//
// Landmarks are chosen farthest first in the map's largest connected part: its cell nearest the
// map's centre, the cell farthest from that, then each time the cell farthest from all
// landmarks so far. Cells that cannot reach them (a pocket with no door) get no bound.

#include <cstdint>
#include <vector>

#include "costmap/costmap.h"

namespace holonav::nav {

class Landmarks {
 public:
  /// step_units: the planner's fixed-point step costs ([diagonal][cell cost], 2^32 a cell).
  /// Recomputes (count Dijkstra floods of the whole map, plus one to start) when the costmap's
  /// static revision, the step costs' table or count changes; count 0 (or less) clears.
  void Update(const Costmap& costmap, const std::uint64_t (&step_units)[2][256], int count);
  /// The goal for the bounds that follow.
  void SetGoal(std::uint32_t goal_index);
  /// A lower bound of the cost from the cell to the goal, in the planner's units (0: none).
  std::uint64_t LowerBound(std::uint32_t index) const {
    std::uint64_t best = 0;
    for (std::size_t k = 0; k < goal_distance_.size(); ++k) {
      const std::uint32_t d = distance_[k * cells_ + index], g = goal_distance_[k];
      if (d == kUnreached || g == kUnreached) continue;
      const std::uint32_t diff = d > g ? d - g : g - d;
      if (diff > best) best = diff;
    }
    return best << kShift;
  }
  int Count() const { return count_; }
  const std::vector<std::uint32_t>& Cells() const { return landmark_cells_; }

 private:
  static constexpr std::uint32_t kUnreached = 0xffffffffu;
  static constexpr int kShift = 20;  ///< planner units (2^-32 cells) per landmark unit

  /// Dijkstra in the symmetric metric from one cell into `out` (kUnreached where not reached).
  void Flood(std::uint32_t from, std::vector<std::uint32_t>& out) const;
  /// The connected part of each cell (0, 1, ...; kUnreached where blocked).
  std::vector<std::uint32_t> Parts() const;

  const Costmap* costmap_ = nullptr;
  std::uint64_t revision_ = ~std::uint64_t{0};
  int count_ = 0;
  std::size_t cells_ = 0;
  int width_ = 0, height_ = 0;
  std::uint32_t step_[2][256] = {};      ///< [diagonal][cell cost], landmark units, rounded down
  std::vector<std::uint32_t> distance_;  ///< [landmark * cells_ + cell]
  std::vector<std::uint32_t> landmark_cells_;
  std::vector<std::uint32_t> goal_distance_;  ///< per landmark, for the goal of SetGoal
};

}  // namespace holonav::nav
