#pragma once
// Floor map files.
//  - ROS map_server: a YAML file (image, resolution, origin [x, y, yaw], negate,
//    occupied_thresh, free_thresh, optional mode trinary | scale | raw) and a PGM image
//    (P5 binary or P2 text; row 0 is the TOP of the map), with map_server's semantics:
//      p = negate ? v / 255 : (255 - v) / 255      (v the pixel value, 0..255 or 0..maxval)
//      trinary: p > occupied_thresh -> 100, p < free_thresh -> 0, else -1
//      scale:   as trinary, but between the thresholds 99 (p - free) / (occ - free)
//      raw:     the value v itself (0..100 meaningful; 255 -> -1 as map_server's int8)
//  - Writing: map_saver's trinary layout (occupied 0, free 254, unknown 205; thresholds
//    0.65 / 0.196), written atomically.

#include <string>
#include <vector>

#include "common/result.h"
#include "map/occupancy_grid.h"

namespace holonav::nav {

enum class MapMode { kTrinary, kScale, kRaw };

/// The parsed YAML (image resolved relative to the YAML's folder).
struct MapMetadata {
  std::string image_path;
  double resolution = 0.0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::kTrinary;
};

/// Reads a map_server YAML. Errors name the file and the key.
Result<MapMetadata> ReadMapYaml(const std::string& yaml_path);

/// Loads a map_server map (YAML + PGM). Errors name the file and the problem.
Result<OccupancyGrid> LoadMapServerMap(const std::string& yaml_path);

/// Writes `grid` as `yaml_path` plus a PGM beside it (same stem), both atomically.
Status WriteMapServerMap(const OccupancyGrid& grid, const std::string& yaml_path);

/// Loads a MovingAI `.map` (type octile, height, width, map, then rows; '.', 'G', 'S' passable,
/// '@', 'O', 'T', 'W' blocked). The grid has resolution 1 and origin 0, so one metre is one
/// cell; MovingAI's (x, y) with y = row from the TOP maps to grid cell (x, height - 1 - y):
/// use MovingAiToCell / CellToMovingAi at the edges.
Result<OccupancyGrid> LoadMovingAiMap(const std::string& path);
Cell MovingAiToCell(const OccupancyGrid& grid, int x, int y);
Eigen::Vector2d CellToMovingAi(const OccupancyGrid& grid, const Eigen::Vector2d& cell_xy);

/// One MovingAI scenario line.
struct MovingAiProblem {
  int bucket = 0;
  int start_x = 0, start_y = 0, goal_x = 0, goal_y = 0;  ///< MovingAI coordinates
  double optimal_length = 0.0;
};
Result<std::vector<MovingAiProblem>> LoadMovingAiScenarios(const std::string& path);

}  // namespace holonav::nav
