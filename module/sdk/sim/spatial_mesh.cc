#include "sdk/sim/spatial_mesh.h"

#include <cmath>
#include <random>

namespace holonav::sim {

using Eigen::Vector3d;

Status SpatialMeshOptions::Validate() const {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(wall_height_m, 0.1, 20.0))
    return Status::Failure("mesh wall_height_m must be in [0.1, 20] m");
  if (!in(vertex_noise_m, 0.0, 1.0))
    return Status::Failure("mesh vertex_noise_m must be in [0, 1] m");
  if (!in(hole_fraction, 0.0, 1.0)) return Status::Failure("mesh hole_fraction must be in [0, 1]");
  if (!in(floor_patch_m, 0.0, 100.0))
    return Status::Failure("mesh floor_patch_m must be in [0, 100] m");
  return Status::Ok();
}

namespace {

class MeshBuilder {
 public:
  MeshBuilder(const Eigen::Isometry3d& world_T_map, double noise, std::mt19937_64& rng)
      : world_T_map_(world_T_map), noise_(noise), rng_(rng) {}

  /// A quad a-b-c-d (map frame, counter-clockwise) as two triangles.
  void Quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
    const auto base = static_cast<std::uint32_t>(mesh_.vertices.size());
    for (const Vector3d& p : {a, b, c, d}) {
      const Vector3d jitter(noise_ * normal_(rng_), noise_ * normal_(rng_), noise_ * normal_(rng_));
      mesh_.vertices.push_back(world_T_map_ * (p + jitter));
    }
    mesh_.triangles.push_back({base, base + 1, base + 2});
    mesh_.triangles.push_back({base, base + 2, base + 3});
  }
  geometry::TriangleMesh Take() { return std::move(mesh_); }

 private:
  Eigen::Isometry3d world_T_map_;
  double noise_;
  std::mt19937_64& rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  geometry::TriangleMesh mesh_;
};

}  // namespace

geometry::TriangleMesh MakeSpatialMesh(const nav::OccupancyGrid& grid,
                                       const Eigen::Isometry3d& world_T_map,
                                       const SpatialMeshOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::bernoulli_distribution hole(options.hole_fraction);
  MeshBuilder builder(world_T_map, options.vertex_noise_m, rng);
  const double h = options.wall_height_m;
  auto corner = [&](int x, int y, double z) {
    // Map coordinates of cell corner (x, y) (grid units), at height z.
    const double u = x * grid.resolution;
    const double v = y * grid.resolution;
    const double c = std::cos(grid.origin.z());
    const double s = std::sin(grid.origin.z());
    return Vector3d(grid.origin.x() + c * u - s * v, grid.origin.y() + s * u + c * v, z);
  };
  auto solid = [&](int x, int y) {
    return !grid.Contains({x, y}) || grid.At({x, y}) != nav::kFree;
  };
  // Each solid cell's edge towards a free neighbour is a wall face (seen from the free side).
  const int dx[4] = {1, -1, 0, 0};
  const int dy[4] = {0, 0, 1, -1};
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      if (!solid(x, y)) continue;
      for (int k = 0; k < 4; ++k) {
        if (solid(x + dx[k], y + dy[k])) continue;
        if (hole(rng)) continue;
        // The edge's two corners (grid units).
        int x0, y0, x1, y1;
        if (k == 0) {
          x0 = x + 1;
          y0 = y;
          x1 = x + 1;
          y1 = y + 1;
        } else if (k == 1) {
          x0 = x;
          y0 = y + 1;
          x1 = x;
          y1 = y;
        } else if (k == 2) {
          x0 = x + 1;
          y0 = y + 1;
          x1 = x;
          y1 = y + 1;
        } else {
          x0 = x;
          y0 = y;
          x1 = x + 1;
          y1 = y;
        }
        builder.Quad(corner(x0, y0, 0.0), corner(x1, y1, 0.0), corner(x1, y1, h),
                     corner(x0, y0, h));
      }
    }
  }
  if (options.floor_patch_m > 0.0) {
    const int step =
        std::max(1, static_cast<int>(std::lround(options.floor_patch_m / grid.resolution)));
    for (int y = 0; y + step <= grid.height; y += step) {
      for (int x = 0; x + step <= grid.width; x += step) {
        const nav::Cell centre{x + step / 2, y + step / 2};
        if (grid.At(centre) != nav::kFree) continue;
        builder.Quad(corner(x, y, 0.0), corner(x + step, y, 0.0), corner(x + step, y + step, 0.0),
                     corner(x, y + step, 0.0));
      }
    }
  }
  return builder.Take();
}

}  // namespace holonav::sim
