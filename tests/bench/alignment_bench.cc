// holonav-bench-alignment: anchor alignment on the simulated HoloLens mesh (issue: alignment).
//   holonav-bench-alignment [--trials N]
// Per map (willow, depot) and trial: a random true map_T_world, the simulated spatial mesh of
// the map's walls (noise 1 cm, 20 % holes; docs/simulation.md) in that world frame, and a guess
// off by up to 1.0 m (uniform in a disc) and 20 degrees. Success: accepted and within 5 cm and
// 0.5 degrees of the truth.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "alignment/alignment.h"
#include "alignment/map_capture.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "sdk/sim/spatial_mesh.h"
#include "stats.h"

namespace {

using holonav::bench::Percentile;

}  // namespace

int main(int argc, char** argv) {
  using namespace holonav;
  int trials = 100;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--trials") == 0) trials = std::max(1, std::atoi(argv[i + 1]));
  }
  std::printf("## Anchor alignment (holonav-bench-alignment --trials %d)\n\n", trials);
  std::printf(
      "| map | trials | success (<= 5 cm, 0.5 deg) | refused | accepted wrongly | position error "
      "median / p95 (cm) | yaw error median / p95 (deg) | time median / p95 (ms) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const char* name : {"willow-2010-02-18-0.10", "depot"}) {
    auto grid = nav::LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/" + name + ".yaml");
    if (!grid) {
      std::printf("| %s | cannot load: %s |\n", name, grid.error().c_str());
      continue;
    }
    const nav::ChamferField field(*grid);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<double> position_errors, yaw_errors, times;
    int success = 0, refused = 0, wrong = 0;
    for (int t = 0; t < trials; ++t) {
      const Eigen::Vector3d truth(10.0 * (unit(rng) - 0.5), 10.0 * (unit(rng) - 0.5),
                                  2.0 * M_PI * unit(rng));
      Eigen::Isometry3d map_T_world = geometry::FromPlanar(truth.x(), truth.y(), truth.z());
      map_T_world.translation().z() = 1.2;
      sim::SpatialMeshOptions mesh_options;
      mesh_options.seed = 1000 + t;
      const auto mesh =
          sim::MakeSpatialMesh(*grid, map_T_world.inverse(Eigen::Isometry), mesh_options);
      const double r = 1.0 * std::sqrt(unit(rng)), a = 2.0 * M_PI * unit(rng);
      const Eigen::Vector3d guess =
          truth + Eigen::Vector3d(r * std::cos(a), r * std::sin(a),
                                  (2.0 * unit(rng) - 1.0) * 20.0 * M_PI / 180.0);
      const nav::AlignmentResult result =
          nav::Align(mesh, Eigen::Vector4d(0, 0, 1, 1.2), field, guess);
      times.push_back(result.time_ms);
      const double position_error = std::hypot(result.x - truth.x(), result.y - truth.y());
      const double yaw_error = std::abs(std::remainder(result.yaw - truth.z(), 2.0 * M_PI));
      const bool close = position_error <= 0.05 && yaw_error <= 0.5 * M_PI / 180.0;
      if (!result.accepted) {
        ++refused;
        continue;
      }
      position_errors.push_back(100.0 * position_error);
      yaw_errors.push_back(yaw_error * 180.0 / M_PI);
      close ? ++success : ++wrong;
    }
    std::printf("| %s | %d | %.0f %% | %d | %d | %.2f / %.2f | %.3f / %.3f | %.0f / %.0f |\n", name,
                trials, 100.0 * success / trials, refused, wrong, Percentile(position_errors, 0.5),
                Percentile(position_errors, 0.95), Percentile(yaw_errors, 0.5),
                Percentile(yaw_errors, 0.95), Percentile(times, 0.5), Percentile(times, 0.95));
    std::fflush(stdout);
  }
  // Map capture: the captured map's occupied cells against the true map's walls (the
  // free-space boundary: non-free cells next to a free cell), in the map frame.
  std::printf(
      "\nMap capture (holonav-map capture) against the true floor map: IoU of occupied cells\n\n");
  std::printf(
      "| map | resolution (m) | captured occupied | true wall cells | IoU | IoU within one cell "
      "|\n|---|---|---|---|---|---|\n");
  for (const char* name : {"willow-2010-02-18-0.10", "depot"}) {
    auto grid = nav::LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/" + name + ".yaml");
    if (!grid) continue;
    Eigen::Isometry3d map_T_world = Eigen::Isometry3d::Identity();
    map_T_world.translation().z() = 1.2;
    const auto mesh = sim::MakeSpatialMesh(*grid, map_T_world.inverse(Eigen::Isometry),
                                           sim::SpatialMeshOptions{});
    nav::MapCaptureOptions capture_options;
    capture_options.resolution_m = grid->resolution;
    auto captured = nav::CaptureMap(mesh, Eigen::Vector4d(0, 0, 1, 1.2), capture_options);
    if (!captured) continue;
    auto wall = [&](int x, int y) {
      auto is_free = [&](int a, int b) {
        return grid->Contains({a, b}) && grid->At({a, b}) == nav::kFree;
      };
      return grid->Contains({x, y}) && !is_free(x, y) &&
             (is_free(x + 1, y) || is_free(x - 1, y) || is_free(x, y + 1) || is_free(x, y - 1));
    };
    std::vector<std::uint8_t> occupied(grid->data.size(), 0);
    for (int v = 0; v < captured->height; ++v) {
      for (int u = 0; u < captured->width; ++u) {
        if (captured->At({u, v}) != nav::kOccupied) continue;
        const Eigen::Vector2d p = captured->CellCenter({u, v});
        if (const auto c = grid->CellAt(p.x(), p.y()))
          occupied[static_cast<std::size_t>(c->y) * grid->width + c->x] = 1;
      }
    }
    std::size_t both = 0, either = 0, walls = 0, captured_cells = 0, near_both = 0, near_either = 0;
    for (int y = 0; y < grid->height; ++y) {
      for (int x = 0; x < grid->width; ++x) {
        const bool a = occupied[static_cast<std::size_t>(y) * grid->width + x], b = wall(x, y);
        both += a && b;
        either += a || b;
        walls += b;
        captured_cells += a;
        // Within one cell: a counts if a wall is among its 8 neighbours, and vice versa.
        bool a_near = false, b_near = false;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if (!grid->Contains({x + dx, y + dy})) continue;
            a_near |= wall(x + dx, y + dy);
            b_near |= occupied[static_cast<std::size_t>(y + dy) * grid->width + x + dx] != 0;
          }
        }
        near_both += (a && a_near) + (b && b_near);
        near_either += a + b;
      }
    }
    std::printf("| %s | %.2f | %zu | %zu | %.2f | %.2f |\n", name, grid->resolution, captured_cells,
                walls, static_cast<double>(both) / either,
                static_cast<double>(near_both) / near_either);
  }
  return 0;
}
