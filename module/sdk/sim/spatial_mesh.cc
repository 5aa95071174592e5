#include "sdk/sim/spatial_mesh.h"

#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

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
  const SiteChanges& c = changes;
  for (auto [name, v] : {std::pair{"furniture_per_100m2", c.furniture_per_100m2},
                         std::pair{"people_per_100m2", c.people_per_100m2},
                         std::pair{"glass_per_100m", c.glass_per_100m},
                         std::pair{"door_leaves_per_100m", c.door_leaves_per_100m}}) {
    if (!in(v, 0.0, 100.0)) return Status::Failure(std::string("mesh ") + name + " in [0, 100]");
  }
  if (!in(c.scale_error, -0.2, 0.2)) return Status::Failure("mesh scale_error in [-0.2, 0.2]");
  if (!std::isfinite(c.radius_m)) return Status::Failure("mesh changes radius_m must be finite");
  return Status::Ok();
}

namespace {

class MeshBuilder {
 public:
  MeshBuilder(const Eigen::Isometry3d& world_T_map, double noise, const SiteChanges& changes,
              std::mt19937_64& rng)
      : world_T_map_(world_T_map), noise_(noise), changes_(changes), rng_(rng) {}

  /// A quad a-b-c-d (map frame, counter-clockwise) as two triangles.
  void Quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
    const auto base = static_cast<std::uint32_t>(mesh_.vertices.size());
    for (const Vector3d& p : {a, b, c, d}) {
      const Vector3d jitter(noise_ * normal_(rng_), noise_ * normal_(rng_), noise_ * normal_(rng_));
      Vector3d q = p + jitter;
      // The scale error stretches the floor plan, not the heights.
      q.head<2>() = changes_.scale_centre_in_map +
                    (1.0 + changes_.scale_error) * (q.head<2>() - changes_.scale_centre_in_map);
      mesh_.vertices.push_back(world_T_map_ * q);
    }
    mesh_.triangles.push_back({base, base + 1, base + 2});
    mesh_.triangles.push_back({base, base + 2, base + 3});
  }
  /// A box standing on the floor (map frame): centre (x, y), sides, heading, height; its four
  /// sides and its top.
  void Box(const Eigen::Vector2d& centre, double length, double width, double yaw, double height) {
    const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), v(-std::sin(yaw), std::cos(yaw));
    Eigen::Vector2d c[4] = {
        centre + 0.5 * length * u + 0.5 * width * v, centre - 0.5 * length * u + 0.5 * width * v,
        centre - 0.5 * length * u - 0.5 * width * v, centre + 0.5 * length * u - 0.5 * width * v};
    auto at = [](const Eigen::Vector2d& p, double z) { return Vector3d(p.x(), p.y(), z); };
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d& a = c[k];
      const Eigen::Vector2d& b = c[(k + 1) % 4];
      Quad(at(a, 0.0), at(b, 0.0), at(b, height), at(a, height));
    }
    Quad(at(c[0], height), at(c[1], height), at(c[2], height), at(c[3], height));
  }
  geometry::TriangleMesh Take() { return std::move(mesh_); }

 private:
  Eigen::Isometry3d world_T_map_;
  double noise_;
  SiteChanges changes_;
  std::mt19937_64& rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  geometry::TriangleMesh mesh_;
};

}  // namespace

SiteChanges ChangedSite() {
  SiteChanges c;
  c.furniture_per_100m2 = 4.0;
  c.people_per_100m2 = 2.0;
  c.glass_per_100m = 3.0;
  c.door_leaves_per_100m = 2.0;
  return c;
}

geometry::TriangleMesh MakeSpatialMesh(const nav::OccupancyGrid& grid,
                                       const Eigen::Isometry3d& world_T_map,
                                       const SpatialMeshOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::bernoulli_distribution hole(options.hole_fraction);
  const SiteChanges& changes = options.changes;
  MeshBuilder builder(world_T_map, options.vertex_noise_m, changes, rng);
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
  auto in_changed_region = [&](const Eigen::Vector2d& p) {
    return changes.radius_m <= 0.0 || (p - changes.centre_in_map).norm() <= changes.radius_m;
  };
  // Each solid cell's edge towards a free neighbour is a wall face (seen from the free side).
  struct Face {
    Vector3d a, b;  ///< map frame, on the floor
  };
  std::vector<Face> faces;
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
        const Face face{corner(x0, y0, 0.0), corner(x1, y1, 0.0)};
        faces.push_back(face);
        // Without unseen stretches each face is emitted at once (the seeds' streams as before).
        if (changes.glass_per_100m <= 0.0) {
          builder.Quad(face.a, face.b, Vector3d(face.b.x(), face.b.y(), h),
                       Vector3d(face.a.x(), face.a.y(), h));
        }
      }
    }
  }
  // Unseen stretches (glass, open doorways): discs about random wall points whose faces are
  // left out; open door leaves square to the wall at other random wall points.
  std::vector<std::pair<Eigen::Vector2d, double>> gaps;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::size_t> changed_faces;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (in_changed_region(0.5 * (faces[i].a + faces[i].b).head<2>())) changed_faces.push_back(i);
  }
  const double wall_m = changed_faces.size() * grid.resolution;
  auto random_face = [&]() -> const Face& {
    return faces[changed_faces[static_cast<std::size_t>(unit(rng) * changed_faces.size()) %
                               changed_faces.size()]];
  };
  if (!changed_faces.empty()) {
    const int n_gaps = static_cast<int>(std::lround(changes.glass_per_100m * wall_m / 100.0));
    for (int g = 0; g < n_gaps; ++g) {
      const Face& f = random_face();
      gaps.push_back({0.5 * (f.a + f.b).head<2>(), 0.5 + 1.5 * unit(rng)});  // 1-4 m long
    }
  }
  for (const Face& f : faces) {
    if (changes.glass_per_100m <= 0.0) break;  // emitted above
    const Eigen::Vector2d mid = 0.5 * (f.a + f.b).head<2>();
    bool unseen = false;
    for (const auto& [centre, radius] : gaps) unseen |= (mid - centre).norm() < radius;
    if (unseen) continue;
    builder.Quad(f.a, f.b, Vector3d(f.b.x(), f.b.y(), h), Vector3d(f.a.x(), f.a.y(), h));
  }
  if (!changed_faces.empty()) {
    const int n_doors =
        static_cast<int>(std::lround(changes.door_leaves_per_100m * wall_m / 100.0));
    for (int d = 0; d < n_doors; ++d) {
      const Face& f = random_face();
      const Eigen::Vector2d along = (f.b - f.a).head<2>().normalized();
      const Eigen::Vector2d into(-along.y(), along.x());  // faces run counter-clockwise: free left
      const Eigen::Vector2d centre = 0.5 * (f.a + f.b).head<2>() + 0.47 * into;
      builder.Box(centre, 0.9, 0.05, std::atan2(into.y(), into.x()), 2.0);
    }
  }
  // Furniture and people on free floor (every cell under the footprint free).
  std::vector<nav::Cell> free_cells;
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      if (grid.At({x, y}) != nav::kFree) continue;
      const Vector3d p = corner(x, y, 0.0);
      if (in_changed_region(p.head<2>())) free_cells.push_back({x, y});
    }
  }
  const double free_m2 = free_cells.size() * grid.resolution * grid.resolution;
  auto place = [&](double length, double width, double height) {
    for (int attempt = 0; attempt < 50 && !free_cells.empty(); ++attempt) {
      const nav::Cell c =
          free_cells[static_cast<std::size_t>(unit(rng) * free_cells.size()) % free_cells.size()];
      const Eigen::Vector2d centre = grid.CellCenter(c);
      const double yaw = M_PI * unit(rng);
      bool fits = true;
      const double r = 0.5 * std::hypot(length, width);
      for (double ox = -r; ox <= r && fits; ox += grid.resolution) {
        for (double oy = -r; oy <= r && fits; oy += grid.resolution) {
          const auto cell = grid.CellAt(centre.x() + ox, centre.y() + oy);
          fits = cell && grid.At(*cell) == nav::kFree;
        }
      }
      if (!fits) continue;
      builder.Box(centre, length, width, yaw, height);
      return;
    }
  };
  const int n_furniture =
      static_cast<int>(std::lround(changes.furniture_per_100m2 * free_m2 / 100));
  for (int i = 0; i < n_furniture; ++i) {
    place(0.4 + 1.2 * unit(rng), 0.4 + 1.2 * unit(rng), 0.4 + 0.7 * unit(rng));
  }
  const int n_people = static_cast<int>(std::lround(changes.people_per_100m2 * free_m2 / 100));
  for (int i = 0; i < n_people; ++i) place(0.45, 0.3, 1.6 + 0.3 * unit(rng));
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
