#pragma once
// Anchor alignment (method.md §4): map_T_world from the HoloLens spatial mesh and the 2D floor
// map. The paper renders the mesh from the top and registers the render onto the floor map from
// a guess the user gives; here:
//   1. render: the mesh between floor + 0.1 m and floor + 2.0 m (walls and furniture, not the
//      floor), clipped to that height band and projected orthographically onto the floor at the
//      map's resolution: one 2D point per pixel, the mean of the outline samples in it (walls
//      project to lines; sampling keeps sub-pixel positions), or the pixel centre of a filled
//      surface (OpenCV rasterisation); only where the mesh also stands above wall_top_m (walls
//      by height: a wall reaches from the floor to above furniture, a table or a box does not);
//   2. the map's walls are the boundary of its free space (the cells a depth camera sees); their
//      Euclidean distance transform is the chamfer field (metres, bilinear);
//   3. coarse search in SE(2) around the guess (+-search_radius_m, +-search_yaw_rad) on a
//      pyramid: a coarse grid of poses scored on a subsample of points with a truncated chamfer
//      distance, the best candidates refined on finer grids;
//   4. Gauss-Newton on the inlier points (chamfer distance < inlier_distance_m), with the
//      covariance of (x, y, yaw) from the normal equations scaled by the residual variance.
// A result is refused (the previous alignment stays in force) when it is not distinct (the
// best match is not clearly better than the next distinct one, point by point: a corridor
// without features, a repeated room), when too few points match, when the residual is too
// large, or when the best match lies on the edge of the search window (the guess is further off
// than the search reaches). Everything in metres and radians.

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"

namespace holonav::nav {

struct AlignmentOptions {
  double band_low_m = 0.1;  ///< above the floor
  double band_high_m = 2.0;
  double search_radius_m = 1.2;  ///< coarse search half-width around the guess
  double search_yaw_rad = 0.40;  ///< ~23 degrees
  /// Walls by height: a point counts only where the mesh also stands in [wall_top_m, band_high_m]
  /// within a pixel (furniture, boxes and tables stay below); <= band_low_m: every point counts.
  double wall_top_m = 1.5;
  /// Chamfer distances are capped here in the search and in the distinctness test, so that what
  /// the map does not have (furniture, people) costs the same at every pose.
  double truncation_m = 0.5;
  double inlier_distance_m = 0.10;  ///< a point within this of a map wall matches
  /// Below this share of matching points the result is refused: the least evidence that the
  /// mesh is of this map (with walls by height a changed site matches 50 % and more).
  double min_inlier_ratio = 0.3;
  /// Distinctness: the best match must beat the next distinct one (further than distinct_m at
  /// the pivot or distinct_rad) in mean truncated distance by this many standard errors of what
  /// noise alone gives (the matched points' RMS, sqrt(2) per point). The points along a wall are
  /// not independent: one per correlation_length_m of wall is counted.
  double distinct_sigmas = 4.0;
  double distinct_m = 0.3;
  double distinct_rad = 3.0 * M_PI / 180.0;
  double correlation_length_m = 0.5;
  /// The refinement fits a scale of the mesh about the pivot as a nuisance with this prior
  /// sigma (a map drawn at a slightly wrong scale); 0: rigid. map_T_world stays rigid.
  double scale_prior_sigma = 0.02;
  /// Inlier RMS above this is refused: points spread evenly over the inlier distance have an RMS
  /// of inlier_distance / sqrt(3) (5.8 cm), which is no match; a mesh's noise (1-2 cm) plus a
  /// map's drawing error stays below 4 cm.
  double max_residual_m = 0.04;
  std::size_t coarse_points = 600;  ///< points scored in the coarse search
  std::size_t max_points = 6000;    ///< points used in the refinement (evenly subsampled)
  /// Only mesh within this horizontal distance of `local_centre_in_world` (re-anchoring);
  /// <= 0: the whole mesh.
  double local_radius_m = 0.0;
  Eigen::Vector2d local_centre_in_world = Eigen::Vector2d::Zero();
  /// The search turns about this world point (x, y): where the guess is best known, i.e. the
  /// device. Empty: about the world origin, which couples a yaw error into a translation error
  /// of |origin - device| * yaw once the device has walked away from where its app started.
  std::optional<Eigen::Vector2d> pivot_in_world;
  Status Validate() const;
};

struct AlignmentResult {
  bool accepted = false;
  std::string reason;  ///< why it was refused (empty when accepted)
  Eigen::Isometry3d map_T_world = Eigen::Isometry3d::Identity();  ///< z from the floor plane
  double x = 0.0, y = 0.0, yaw = 0.0;                             ///< the SE(2) part
  double inlier_ratio = 0.0;
  double residual_rms_m = 0.0;  ///< of the inliers
  double scale_error = 0.0;     ///< the mesh is (1 + this) times the map (a nuisance, not applied)
  /// How much better than the next distinct match (standard errors; see distinct_sigmas), and
  /// that match (x, y, yaw like the result's); NaN when no distinct candidate was scored.
  double distinctness = NAN;
  Eigen::Vector3d runner_up = Eigen::Vector3d::Constant(NAN);
  /// x (m), y (m) of the pivot on the map (the world origin without one), yaw (rad).
  Eigen::Vector3d stddev = Eigen::Vector3d::Constant(NAN);
  std::size_t points = 0;  ///< rendered wall points used
  double time_ms = 0.0;
};

/// The walls of the mesh as 2D points in the world frame (step 1). `floor_plane` is
/// (a, b, c, d) with a unit normal pointing up, world frame.
std::vector<Eigen::Vector2d> RenderWallPoints(const geometry::TriangleMesh& mesh,
                                              const Eigen::Vector4d& floor_plane,
                                              double resolution_m, const AlignmentOptions& options);

/// A chamfer field of a floor map (step 2), kept for many alignments.
class ChamferField {
 public:
  explicit ChamferField(const OccupancyGrid& map);
  /// Distance (m) from map point (x, y) to the nearest wall, bilinear; `gradient` optional.
  double Distance(double x, double y, Eigen::Vector2d* gradient = nullptr) const;
  const OccupancyGrid& Map() const { return map_; }

 private:
  OccupancyGrid map_;
  int corners_width_ = 0, corners_height_ = 0;
  std::vector<float> distance_;  ///< per cell corner, metres
};

/// Aligns; `guess` is map_T_world in SE(2) (x, y, yaw).
AlignmentResult Align(const geometry::TriangleMesh& mesh, const Eigen::Vector4d& floor_plane,
                      const ChamferField& field, const Eigen::Vector3d& guess,
                      const AlignmentOptions& options = {});

/// The points-only core of Align (steps 3-4), for callers that render once.
AlignmentResult AlignPoints(const std::vector<Eigen::Vector2d>& world_points,
                            const ChamferField& field, const Eigen::Vector3d& guess,
                            const AlignmentOptions& options);

}  // namespace holonav::nav
