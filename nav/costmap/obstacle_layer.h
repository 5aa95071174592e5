#pragma once
// The live obstacle layer (costmap_2d's / Nav2's obstacle layer, in 2-D): what the robot's
// sensors see now and the floor map does not have, kept per cell of the floor map and written
// into a Costmap's live layer (Costmap::SetLive, then UpdateLive re-inflates the window).
//
// Two sources, kept apart so that one cannot erase what only the other sees:
//   - rays (Pepper's base lasers and sonars): each ray marks its end cell when it hit something
//     within max_mark_range_m, and frees every cell it passed through up to there or up to
//     max_clear_range_m (ray tracing: a person who walked away is cleared by the next scan
//     through where they stood); a ray that reports no return clears its whole length;
//   - surfaces (the HoloLens spatial mesh between the floor and the robot's height, near the
//     robot): each update replaces the surface marks within its radius (a table top the lasers
//     pass under stays until the mesh no longer has it).
// A mark not seen again for decay_s (lasers) or surface_decay_s (mesh) is dropped: what moved
// out of every sensor's view does not block forever. Returns within static_margin_m (and half a
// cell's diagonal) of a static obstacle are the wall itself and not marked (the static layer has
// it).
// Units: metres and seconds; points in the floor map's frame. Not thread-safe.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/result.h"
#include "costmap/costmap.h"

namespace holonav::nav {

struct ObstacleLayerOptions {
  double max_mark_range_m = 2.5;   ///< returns farther than this do not mark (Nav2's default)
  double max_clear_range_m = 3.0;  ///< rays clear up to this (Nav2's raytrace default)
  /// A ray mark not re-seen (nor cleared) for this long is dropped. Long: a box out of view is
  /// still there (with 3 s the robot forgot the box it had just turned from, planned through it
  /// again and swung between two routes); a person who left is cleared by the next ray through
  /// their place, and one who left out of view is forgotten after this.
  double decay_s = 10.0;
  double surface_decay_s = 15.0;  ///< a mesh mark likewise (the mesh comes every ~5 s)
  /// Returns this close to a static obstacle's cell are that obstacle: the wall seen through
  /// the laser's noise (2 sigma 0.04 m), the localization's error (up to 0.055 m in the demo)
  /// and a frame's unknown age (up to 0.035 m at 0.35 m/s): 0.13 m, rounded up. Measured from
  /// the return itself to the obstacle cell's square; a return whose cell's centre is within
  /// this and half a cell's diagonal of the obstacle cell's centre counts too (the test before:
  /// without the half cell, returns off willow's walls were marked, and their inflation closed
  /// doorways on an empty site). The centre test alone left some returns 0.10 m off a post's
  /// face marked (their cell's centre 0.224 m from the post's at 0.10 m cells), and their
  /// inflation closed a corridor DWA could pass.
  double static_margin_m = 0.15;
  /// Each return marks the cells within this distance, not only its own (Nav2's footprint
  /// padding): a live obstacle's place is known only to the sensor's noise (2 cm), the
  /// localization (1-3 cm), the frame's unknown age (up to 0.15 s x 0.35 m/s) and the cell
  /// (2.5 cm); the static layer's walls are where the map says and get no padding.
  double mark_padding_m = 0.10;
  /// Behind a return, this far along the ray counts as seen (SecondsSinceObserved), not as
  /// free: it is the obstacle's own body (a person is ~0.3 m deep) or hidden by it, and nothing
  /// there can reach the robot without passing what the ray sees.
  double occluded_depth_m = 0.5;
  Status Validate() const;
};

/// One ray in the map frame: from the sensor at `origin` towards `end`; `hit`: something is at
/// `end`; otherwise nothing was seen up to `end` (the sensor's range).
struct ObstacleRay {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  bool hit = false;
  bool clears = true;  ///< false: only marks (a sonar cannot say where in its cone it saw nothing)
  /// The angle the reading covers about the ray (a Pepper laser segment: 4 deg): everything in
  /// that wedge nearer than `end` is free, and the clearing sweeps it (a single line would leave
  /// the cells between two segments' lines marked: 15 cm apart at 2 m). 0: the line alone.
  double width_rad = 0.0;
};

class ObstacleLayer {
 public:
  /// For `costmap`'s grid (it outlives the layer); options must be valid.
  ObstacleLayer(Costmap& costmap, const ObstacleLayerOptions& options = {});

  /// One frame of rays taken at time `now_s`: clears what they passed, marks what they hit.
  void AddRays(const std::vector<ObstacleRay>& rays, double now_s);
  /// A surface update: drops the surface marks within `radius_m` of `centre`, then marks
  /// `points` (map frame, already cut to the height band by the caller).
  void SetSurfaces(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre,
                   double radius_m, double now_s);
  /// Drops marks older than their decay; writes every change into the costmap's live layer and
  /// re-inflates it. Returns the number of cells re-costed (0: the costs did not change).
  std::size_t Apply(double now_s);
  /// Removes every mark (at the next Apply).
  void Clear();

  /// The cells marked now (either source).
  std::vector<Cell> MarkedCells() const;
  /// Seconds from the last time a ray swept the cell (clearing it), marked it or was stopped
  /// within occluded_depth_m before it, to `now_s`; +infinity if none ever did. What no ray
  /// reaches (the lasers' blind sectors, behind a wall) grows old here.
  double SecondsSinceObserved(const Cell& cell, double now_s) const {
    const float t = observed_[costmap_.Index(cell)];
    return epoch_ && t != kNever ? now_s - *epoch_ - t : INFINITY;
  }
  /// Counts `cells` as seen at `now_s` (the caller looked there and no ray can reach them).
  void MarkObserved(const std::vector<Cell>& cells, double now_s);
  const ObstacleLayerOptions& Options() const { return options_; }

  /// Whether a return at `p` (map frame) is the map's own wall, not marked: on the map and
  /// within static_margin_m of a static obstacle cell's square, or its cell's centre within
  /// static_margin_m and half a cell's diagonal of a static obstacle cell's centre.
  bool IsMapWall(const Eigen::Vector2d& p) const;

 private:
  static constexpr float kNever = -1e30f;
  /// The time origin of the stored times (the first now_s seen).
  double Epoch(double now_s);
  void Touch(std::size_t index);  ///< remember the cell for the next Apply
  /// `t`: seconds since the epoch.
  bool Marked(std::size_t index, double t) const {
    return ray_seen_[index] >= t - options_.decay_s ||
           surface_seen_[index] >= t - options_.surface_decay_s;
  }

  Costmap& costmap_;
  ObstacleLayerOptions options_;
  std::vector<float> ray_seen_;      ///< time a ray last marked the cell (kNever: not marked)
  std::vector<float> surface_seen_;  ///< likewise for the surfaces
  std::vector<float> observed_;      ///< time a ray last swept or marked the cell (kNever)
  std::vector<std::uint8_t> touched_;
  std::vector<std::uint32_t> touched_list_;  ///< cells whose state may change at the next Apply
  std::vector<std::uint32_t> marked_list_;   ///< cells marked at the last Apply (for decay)
  std::optional<double> epoch_;
};

}  // namespace holonav::nav
