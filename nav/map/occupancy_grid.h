#pragma once
// A 2D occupancy grid in ROS nav_msgs/OccupancyGrid conventions: cell values -1 (unknown) or
// 0..100 (occupancy probability in percent); row-major with row 0 at the BOTTOM of the map
// (the lowest y), column 0 at the lowest x. `origin` is the pose of the lower-left corner of
// cell (0, 0) in the map frame (x, y, yaw), as in map_server's YAML. Units: metres, radians.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace holonav::nav {

inline constexpr std::int8_t kUnknown = -1;
inline constexpr std::int8_t kFree = 0;
inline constexpr std::int8_t kOccupied = 100;

struct Cell {
  int x = 0;  ///< column
  int y = 0;  ///< row, 0 at the bottom
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
};

struct OccupancyGrid {
  int width = 0;
  int height = 0;
  double resolution = 0.05;                          ///< metres per cell
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< x, y, yaw of cell (0,0)'s corner
  std::vector<std::int8_t> data;                     ///< width * height values

  bool Contains(const Cell& c) const { return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height; }
  std::int8_t At(const Cell& c) const { return data[static_cast<std::size_t>(c.y) * width + c.x]; }
  std::int8_t& At(const Cell& c) { return data[static_cast<std::size_t>(c.y) * width + c.x]; }

  /// The cell containing map point (x, y); empty outside the grid.
  std::optional<Cell> CellAt(double x, double y) const;
  /// The map coordinates of a cell's centre.
  Eigen::Vector2d CellCenter(const Cell& c) const;

  /// True for a cell at or above `threshold` (percent). Unknown cells are not occupied.
  bool IsOccupied(const Cell& c, int threshold = 65) const { return At(c) >= threshold; }
  /// The map point (x, y) lies in an occupied cell. Outside the grid: false (no walls known).
  bool IsOccupiedAt(double x, double y, int threshold = 65) const;
};

}  // namespace holonav::nav
