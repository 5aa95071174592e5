#pragma once
// The simulated HoloLens spatial map: the boundary of the floor map's free space (every edge
// between a free cell and a cell that is not free: occupied, unknown or outside the map, which
// is what a depth camera sees of walls and furniture; real scanned maps such as willow draw
// their walls in grey, 'unknown' under map_server's thresholds) extruded from the floor to
// wall_height_m, plus a coarse floor, in the
// HoloLens world frame (z up). Realism: every vertex moves by Gaussian noise (vertex_noise_m
// per axis) and hole_fraction of the wall quads are missing (independently, per quad).
// A site that changed since its map was drawn (SiteChanges, all off by default): furniture and
// people the map does not have, stretches of wall the depth camera does not see (glass, open
// doorways), open door leaves standing out of walls, and a scale error of the mesh.

#include <Eigen/Geometry>
#include <cstdint>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"

namespace holonav::sim {

/// What the site has that its floor map does not (densities per 100 m^2 of free floor or per
/// 100 m of wall; sizes as in an office or a warehouse).
struct SiteChanges {
  double furniture_per_100m2 = 0.0;   ///< boxes 0.4-1.1 m tall, sides 0.4-1.6 m, any heading
  double people_per_100m2 = 0.0;      ///< 0.45 x 0.3 m, 1.6-1.9 m tall
  double glass_per_100m = 0.0;        ///< unseen wall stretches (glass, open doorways), 1-4 m long
  double door_leaves_per_100m = 0.0;  ///< open doors: 0.9 m x 2.0 m leaves square to a wall
  double scale_error = 0.0;  ///< the mesh is (1 + this) times the map about scale_centre_in_map
  Eigen::Vector2d scale_centre_in_map = Eigen::Vector2d::Zero();
  /// Clutter only this close to `centre_in_map` (<= 0: anywhere): a scan's neighbourhood.
  double radius_m = 0.0;
  Eigen::Vector2d centre_in_map = Eigen::Vector2d::Zero();
  bool Any() const {
    return furniture_per_100m2 > 0 || people_per_100m2 > 0 || glass_per_100m > 0 ||
           door_leaves_per_100m > 0 || scale_error != 0;
  }
};

struct SpatialMeshOptions {
  std::uint64_t seed = 3;
  double wall_height_m = 2.5;
  double vertex_noise_m = 0.01;
  double hole_fraction = 0.2;
  double floor_patch_m = 1.0;  ///< floor triangles per patch of this size over free cells; 0: none
  SiteChanges changes;
  Status Validate() const;
};

/// A site as it stands some time after its map was drawn: furniture 4 and people 2 per 100 m^2,
/// 3 unseen stretches (glass, open doorways) and 2 open door leaves per 100 m of wall, no scale
/// error. The simulated site's default (SimWorldOptions::mesh).
SiteChanges ChangedSite();

/// The mesh in the world frame; `world_T_map` places the map (its z = 0 is the floor).
geometry::TriangleMesh MakeSpatialMesh(const nav::OccupancyGrid& grid,
                                       const Eigen::Isometry3d& world_T_map,
                                       const SpatialMeshOptions& options);

}  // namespace holonav::sim
