#pragma once
// The simulated HoloLens spatial map: the boundary of the floor map's free space (every edge
// between a free cell and a cell that is not free: occupied, unknown or outside the map, which
// is what a depth camera sees of walls and furniture; real scanned maps such as willow draw
// their walls in grey, 'unknown' under map_server's thresholds) extruded from the floor to
// wall_height_m, plus a coarse floor, in the
// HoloLens world frame (z up). Realism: every vertex moves by Gaussian noise (vertex_noise_m
// per axis) and hole_fraction of the wall quads are missing (independently, per quad).

#include <Eigen/Geometry>
#include <cstdint>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"

namespace holonav::sim {

struct SpatialMeshOptions {
  std::uint64_t seed = 3;
  double wall_height_m = 2.5;
  double vertex_noise_m = 0.01;
  double hole_fraction = 0.2;
  double floor_patch_m = 1.0;  ///< floor triangles per patch of this size over free cells; 0: none
  Status Validate() const;
};

/// The mesh in the world frame; `world_T_map` places the map (its z = 0 is the floor).
geometry::TriangleMesh MakeSpatialMesh(const nav::OccupancyGrid& grid,
                                       const Eigen::Isometry3d& world_T_map,
                                       const SpatialMeshOptions& options);

}  // namespace holonav::sim
