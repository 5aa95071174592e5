#pragma once
// A 2D costmap on a floor map (costmap_2d / Nav2 conventions): cost per cell, uint8.
//   254 lethal (an obstacle cell), 253 inscribed (the robot's centre here touches an obstacle),
//   252 exp(-k (d - r_inscribed)) for d up to the inflation radius, 0 beyond; 255 unknown when
//   unknown space is not an obstacle.
// Layers: the static map; obstacles added at run time (discs, e.g. from the web page); and the
// live layer (what the robot's sensors see now: nav/costmap/obstacle_layer.h). All feed one
// inflation by a Euclidean distance transform (OpenCV), not a per-cell search. A change of the
// static or run-time layers re-inflates the whole map (Reinflate); a change of the live layer
// re-inflates only the window it can reach (UpdateLive), so a laser frame costs a window's work.
// The costs without the live layer (StaticData) stay available: every live obstacle only raises
// costs above them, so bounds built on them (the planner's landmarks) stay admissible.
// Costs measure between cell centres, as Nav2's do, which on coarse cells is up to a cell's
// diagonal more than the room there is (the wall may be at a cell's corner, the robot at the
// other corner of its own): the controller's collision check uses ClearanceAt instead, measured
// to the obstacle cells' squares.

#include <cstdint>
#include <optional>
#include <vector>

#include "common/result.h"
#include "map/occupancy_grid.h"

namespace holonav::nav {

inline constexpr std::uint8_t kFreeCost = 0;
inline constexpr std::uint8_t kInscribedCost = 253;
inline constexpr std::uint8_t kLethalCost = 254;
inline constexpr std::uint8_t kUnknownCost = 255;

struct CostmapOptions {
  double inscribed_radius_m = 0.25;  ///< Pepper's base (the robot fits in a 0.25 m circle)
  double inflation_radius_m = 0.55;  ///< costs fall to 0 beyond this (Nav2's default)
  double cost_scaling_factor = 3.0;  ///< k in 252 exp(-k (d - r_inscribed)), 1/m
  int occupied_threshold = 65;       ///< map values >= this are obstacles (percent)
  bool unknown_is_obstacle = true;   ///< scanned maps (willow) draw walls in 'unknown' grey
  Status Validate() const;
};

class Costmap {
 public:
  Costmap(const OccupancyGrid& map, const CostmapOptions& options);

  int Width() const { return width_; }
  int Height() const { return height_; }
  double Resolution() const { return map_.resolution; }
  const OccupancyGrid& Map() const { return map_; }
  const CostmapOptions& Options() const { return options_; }

  bool Contains(const Cell& c) const {
    return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_;
  }
  std::uint8_t Cost(const Cell& c) const { return cost_[Index(c)]; }
  const std::uint8_t* Data() const { return cost_.data(); }
  /// Cost at a map point; lethal outside the map.
  std::uint8_t CostAt(double x, double y) const;
  /// The robot's centre may be here: inside the map and cheaper than inscribed.
  bool Traversable(const Cell& c) const { return Contains(c) && Cost(c) < kInscribedCost; }
  /// Distance (m) from a cell to the nearest obstacle, as the inflation saw it.
  double ObstacleDistance(const Cell& c) const { return distance_m_[Index(c)]; }
  /// Distance (m) from a cell to the nearest obstacle of the static and run-time layers (the
  /// live layer left out): what tells a return off the map's wall from one off a new obstacle.
  double StaticObstacleDistance(const Cell& c) const { return static_distance_m_[Index(c)]; }
  /// A lower bound (m) on the distance from the map point (x, y) to the nearest obstacle cell of
  /// any layer, measured to the cell's square (the wall may be anywhere in it), not to its centre
  /// as ObstacleDistance is; at most the inflation radius; 0 in an obstacle cell and off the map.
  /// Exact on the lattice of the cells' centres, corners and edge midpoints (half a cell apart);
  /// between its points, the best of the 4 around of its value less the distance to it: at most
  /// 0.71 of a cell below the true distance, typically a few hundredths of a cell. A
  /// circular robot of radius r centred at (x, y) touches no obstacle cell when this is >= r.
  double ClearanceAt(double x, double y) const;
  /// ClearanceAt(x, y) < floor_m, exactly, without its square roots where the 4 lattice values
  /// around (x, y) decide it alone (DWA asks this of every roll-out step near an obstacle).
  bool ClearanceBelow(double x, double y, double floor_m) const;

  /// Run-time obstacle layer: a disc on the map (metres); Reinflate() applies it.
  void AddObstacleDisc(double x, double y, double radius_m);
  void ClearObstacles();
  /// Recomputes the costs from every layer, over the whole map.
  void Reinflate();

  /// Live layer: marks (or frees) one cell; UpdateLive() applies the changes.
  void SetLive(const Cell& c, bool occupied);
  bool Live(const Cell& c) const { return live_obstacle_[Index(c)] != 0; }
  /// Re-inflates the window the live changes since the last call can reach (their bounding box
  /// grown by the inflation radius); nothing when nothing changed. Returns the cells re-costed.
  std::size_t UpdateLive();
  /// The costs of the static and run-time layers alone (no live layer), for every cell.
  const std::uint8_t* StaticData() const { return static_cost_.data(); }
  /// Changes whenever the static or run-time layers' costs may have (each Reinflate).
  std::uint64_t StaticRevision() const { return static_revision_; }

  /// Changes whenever the costs may have (each Reinflate or UpdateLive that changed cells),
  /// unique across costmaps: for caches built from them.
  std::uint64_t Revision() const { return revision_; }
  /// The cells (inclusive box) whose costs may differ between `revision` and now, when only
  /// live updates happened in between and the log still holds them (an empty box when nothing
  /// changed); nullopt: assume all.
  struct Box {
    int x0, y0, x1, y1;
  };
  std::optional<Box> ChangedSince(std::uint64_t revision) const;
  std::size_t Index(const Cell& c) const { return static_cast<std::size_t>(c.y) * width_ + c.x; }

 private:
  /// The cost of cell i at an obstacle distance (m), unknown space as the options say.
  std::uint8_t CellCost(std::size_t i, double metres) const;

  OccupancyGrid map_;
  CostmapOptions options_;
  int width_, height_;
  std::vector<std::uint8_t> static_obstacle_;  ///< 1 where the map is an obstacle
  std::vector<std::uint8_t> runtime_obstacle_;
  std::vector<std::uint8_t> live_obstacle_;
  std::vector<std::uint8_t> cost_;
  std::vector<std::uint8_t> static_cost_;
  std::vector<float> distance_m_;
  std::vector<float> static_distance_m_;
  /// ClearanceAt's exact distances (m, capped at the inflation radius) at the points of the
  /// half-cell lattice: (2 width + 1) columns by (2 height + 1) rows, point (i, j) at cell
  /// coordinates (i / 2, j / 2) from the map's corner; cell (x, y)'s centre is (2x + 1, 2y + 1).
  std::vector<float> clearance_m_;
  int lattice_width_ = 0;
  double origin_cos_ = 1.0, origin_sin_ = 0.0;  ///< the map origin's yaw
  /// The lattice square a point is in: its lower-left point's value (row0[0], row0[1] to the
  /// right, and row0[lattice_width_] up) and the point's place in it, in lattice units [0, 1).
  struct LatticeSquare {
    const float* row0 = nullptr;
    double fu = 0.0, fv = 0.0;
  };
  /// Empty off the map.
  std::optional<LatticeSquare> LatticeSquareAt(double x, double y) const;
  /// ClearanceAt on the map: the best of the square's 4 bounds.
  double Clearance(const LatticeSquare& square) const;
  std::uint64_t revision_ = 0;
  std::uint64_t static_revision_ = 0;
  std::optional<Box> dirty_;  ///< live cells changed since the last UpdateLive
  /// (revision before, revision after, box) of the latest live updates, oldest first.
  struct Change {
    std::uint64_t from, to;
    Box box;
  };
  std::vector<Change> changes_;
};

/// The Nav2 inflation cost for an obstacle distance d (m).
std::uint8_t InflationCost(double distance_m, const CostmapOptions& options);

}  // namespace holonav::nav
