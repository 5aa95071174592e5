#pragma once
// The grid planners' lattice: 8-connected, no corner cutting (a diagonal step needs both side
// cells traversable; traversable: cost below inscribed). One definition for the search and for
// the landmarks' floods, whose bounds are only admissible on the same steps.

#include <cstddef>
#include <cstdint>

#include "costmap/costmap.h"

namespace holonav::nav {

/// visit(next_index, next_x, next_y, diagonal) for every step from cell (x, y) of a costmap of
/// width x height cells with costs `cost` (row-major).
template <typename Visit>
inline void ForEachLatticeStep(const std::uint8_t* cost, int width, int height, int x, int y,
                               Visit&& visit) {
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const std::ptrdiff_t here = static_cast<std::ptrdiff_t>(y) * width + x;
  const bool border = x == 0 || y == 0 || x == width - 1 || y == height - 1;
  for (int k = 0; k < 8; ++k) {
    const int nx = x + kDx[k], ny = y + kDy[k];
    if (border && (nx < 0 || ny < 0 || nx >= width || ny >= height)) continue;
    const std::ptrdiff_t next = here + static_cast<std::ptrdiff_t>(kDy[k]) * width + kDx[k];
    if (cost[next] >= kInscribedCost) continue;
    const bool diagonal = k >= 4;
    if (diagonal &&
        (cost[here + kDx[k]] >= kInscribedCost || cost[next - kDx[k]] >= kInscribedCost))
      continue;
    visit(static_cast<std::uint32_t>(next), nx, ny, diagonal);
  }
}

}  // namespace holonav::nav
