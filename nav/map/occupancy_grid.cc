#include "map/occupancy_grid.h"

#include <cmath>

namespace holonav::nav {

std::optional<Cell> OccupancyGrid::CellAt(double x, double y) const {
  const double c = std::cos(origin.z());
  const double s = std::sin(origin.z());
  const double dx = x - origin.x();
  const double dy = y - origin.y();
  const double u = (c * dx + s * dy) / resolution;  // in the grid's own axes
  const double v = (-s * dx + c * dy) / resolution;
  if (!std::isfinite(u) || !std::isfinite(v)) return std::nullopt;
  const Cell cell{static_cast<int>(std::floor(u)), static_cast<int>(std::floor(v))};
  if (!Contains(cell)) return std::nullopt;
  return cell;
}

Eigen::Vector2d OccupancyGrid::CellCenter(const Cell& cell) const {
  const double u = (cell.x + 0.5) * resolution;
  const double v = (cell.y + 0.5) * resolution;
  const double c = std::cos(origin.z());
  const double s = std::sin(origin.z());
  return {origin.x() + c * u - s * v, origin.y() + s * u + c * v};
}

bool OccupancyGrid::IsOccupiedAt(double x, double y, int threshold) const {
  const auto cell = CellAt(x, y);
  return cell && IsOccupied(*cell, threshold);
}

}  // namespace holonav::nav
