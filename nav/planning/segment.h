#pragma once
// Whether a straight segment on the map stays in traversable cells: an exact grid traversal
// (Amanatides & Woo). Where the segment goes exactly through a cell corner, both side cells
// must be traversable too (no corner cutting), as on MovingAI's 8-connected grids.

#include <Eigen/Core>
#include <cstdint>

#include "costmap/costmap.h"

namespace holonav::nav {

/// True when every cell the segment from a to b (map metres) passes through is traversable
/// (cost below inscribed) and no costlier than max_cost.
bool SegmentTraversable(const Costmap& costmap, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        std::uint8_t max_cost = kInscribedCost - 1);

}  // namespace holonav::nav
