#include "planning/segment.h"

#include <cmath>
#include <limits>

namespace holonav::nav {

bool SegmentTraversable(const Costmap& costmap, const Eigen::Vector2d& a_map,
                        const Eigen::Vector2d& b_map, std::uint8_t max_cost) {
  const OccupancyGrid& map = costmap.Map();
  // Into grid units (cell (i, j) spans [i, i+1) x [j, j+1)), undoing the origin's pose.
  const double c = std::cos(map.origin.z()), s = std::sin(map.origin.z());
  auto to_grid = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - map.origin.head<2>();
    return Eigen::Vector2d((c * d.x() + s * d.y()) / map.resolution,
                           (-s * d.x() + c * d.y()) / map.resolution);
  };
  const Eigen::Vector2d a = to_grid(a_map), b = to_grid(b_map);
  auto ok = [&](long x, long y) {
    const Cell cell{static_cast<int>(x), static_cast<int>(y)};
    return costmap.Traversable(cell) && costmap.Cost(cell) <= max_cost;
  };
  long x = static_cast<long>(std::floor(a.x())), y = static_cast<long>(std::floor(a.y()));
  const long x_end = static_cast<long>(std::floor(b.x())),
             y_end = static_cast<long>(std::floor(b.y()));
  if (!ok(x, y)) return false;
  const Eigen::Vector2d d = b - a;
  const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double delta_x = d.x() != 0 ? std::abs(1.0 / d.x()) : inf;
  const double delta_y = d.y() != 0 ? std::abs(1.0 / d.y()) : inf;
  double t_x = d.x() != 0 ? ((step_x > 0 ? (x + 1 - a.x()) : (a.x() - x)) * delta_x) : inf;
  double t_y = d.y() != 0 ? ((step_y > 0 ? (y + 1 - a.y()) : (a.y() - y)) * delta_y) : inf;
  const long max_steps = std::abs(x_end - x) + std::abs(y_end - y) + 2;
  for (long n = 0; n < max_steps && (x != x_end || y != y_end); ++n) {
    const double t = std::min(t_x, t_y);
    if (t > 1.0) break;
    if (std::abs(t_x - t_y) < 1e-9) {
      // Through a corner: the diagonal cell, and both side cells must be free.
      if (!ok(x + step_x, y) || !ok(x, y + step_y)) return false;
      x += step_x;
      y += step_y;
      t_x += delta_x;
      t_y += delta_y;
    } else if (t_x < t_y) {
      x += step_x;
      t_x += delta_x;
    } else {
      y += step_y;
      t_y += delta_y;
    }
    if (!ok(x, y)) return false;
  }
  return true;
}

}  // namespace holonav::nav
