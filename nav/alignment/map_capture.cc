#include "alignment/map_capture.h"

#include <cmath>

#include "alignment/render.h"

namespace holonav::nav {

Status MapCaptureOptions::Validate() const {
  if (!(resolution_m >= 0.005 && resolution_m <= 1.0))
    return Status::Failure("resolution must be in [0.005, 1] m");
  if (!(band_high_m > band_low_m && band_low_m >= floor_band_m && floor_band_m > 0)) {
    return Status::Failure("bands must satisfy 0 < floor_band <= band_low < band_high");
  }
  return Status::Ok();
}

Result<OccupancyGrid> CaptureMap(const geometry::TriangleMesh& mesh,
                                 const Eigen::Vector4d& floor_plane,
                                 const MapCaptureOptions& options) {
  if (Status s = options.Validate(); !s.ok) return Error{s.message};
  const auto region = MeshRegion(mesh, options.resolution_m);
  if (!region) return Error{"the mesh is empty or too large to capture at this resolution"};
  const Raster walls = RenderBand(mesh, floor_plane, options.band_low_m, options.band_high_m,
                                  options.resolution_m, *region);
  const Raster floor = RenderBand(mesh, floor_plane, -options.floor_band_m, options.floor_band_m,
                                  options.resolution_m, *region);
  OccupancyGrid grid;
  grid.width = region->width;
  grid.height = region->height;
  grid.resolution = options.resolution_m;
  grid.origin = Eigen::Vector3d(region->origin.x(), region->origin.y(), 0.0);
  grid.data.assign(static_cast<std::size_t>(grid.width) * grid.height, kUnknown);
  for (int v = 0; v < grid.height; ++v) {
    for (int u = 0; u < grid.width; ++u) {
      if (walls.image.at<std::uint8_t>(v, u)) {
        grid.At({u, v}) = kOccupied;
      } else if (floor.image.at<std::uint8_t>(v, u)) {
        grid.At({u, v}) = kFree;
      }
    }
  }
  return grid;
}

}  // namespace holonav::nav
