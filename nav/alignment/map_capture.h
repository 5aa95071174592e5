#pragma once
// Map capture: a floor map (map_server semantics) from the HoloLens spatial mesh, for a site
// with no laser-scanned map. The same top-down render as alignment: cells with mesh between
// floor + band_low and floor + band_high are occupied, cells with floor (|height| <= floor_band)
// and no wall are free, the rest unknown. The map frame is the HoloLens world frame (the
// captured map's map_T_world is the identity, z = the floor's height below the world origin).

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"

namespace holonav::nav {

struct MapCaptureOptions {
  double resolution_m = 0.05;
  double band_low_m = 0.1;
  double band_high_m = 2.0;
  double floor_band_m =
      0.05;  ///< |height| of the floor's mesh (the HoloLens floor is flat to ~1 cm)
  Status Validate() const;
};

Result<OccupancyGrid> CaptureMap(const geometry::TriangleMesh& mesh,
                                 const Eigen::Vector4d& floor_plane,
                                 const MapCaptureOptions& options = {});

}  // namespace holonav::nav
