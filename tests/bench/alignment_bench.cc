// holonav-bench-alignment: anchor alignment on simulated HoloLens meshes (issue 16).
//   holonav-bench-alignment [--trials N]
// Per map (willow, depot, warehouse) and trial: the device stands at a random free spot (0.5 m
// from walls); a random true map_T_world (+-10 m, any yaw); the simulated spatial mesh of what
// the device scanned (within 8 m of it; 1 cm noise, 20 % of the wall quads missing;
// docs/simulation.md) in that world frame; and a person's guess: right within 0.9 m at the
// device (uniform in a disc) and 18 degrees (uniform), the search turning about the device.
// Sites: clean (the map's walls), changed (furniture 4 and people 2 per 100 m^2, 3 unseen
// stretches of 1-4 m and 2 open door leaves per 100 m of wall, a 1 % scale error about the
// device), and another building's mesh (changed, from another map) that must be refused.
// Errors at the device. Success: accepted within 5 cm and 0.5 degrees; wrong: accepted off by
// more than 20 cm or 2 degrees. Two more tables run the same trials side by side with the
// changed-site parts off (every point in the band, a 50 % inlier ratio, no distinctness test,
// rigid), and also with the search about the world origin: the aligner before issue 16.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "alignment/alignment.h"
#include "alignment/map_capture.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "sdk/sim/spatial_mesh.h"
#include "stats.h"

namespace {

using holonav::bench::Percentile;
using namespace holonav;

const char* kMaps[] = {"willow-2010-02-18-0.10", "depot", "warehouse"};

/// A free spot with every cell within `clearance_m` free.
Eigen::Vector2d RandomFreeSpot(const nav::OccupancyGrid& grid, std::mt19937_64& rng,
                               double clearance_m) {
  std::uniform_int_distribution<int> x(0, grid.width - 1), y(0, grid.height - 1);
  for (;;) {
    const nav::Cell c{x(rng), y(rng)};
    if (grid.At(c) != nav::kFree) continue;
    const Eigen::Vector2d p = grid.CellCenter(c);
    bool clear = true;
    for (double dx = -clearance_m; dx <= clearance_m && clear; dx += grid.resolution) {
      for (double dy = -clearance_m; dy <= clearance_m && clear; dy += grid.resolution) {
        const auto n = grid.CellAt(p.x() + dx, p.y() + dy);
        clear = n && grid.At(*n) == nav::kFree;
      }
    }
    if (clear) return p;
  }
}

sim::SiteChanges Changed(const Eigen::Vector2d& device_in_map, double scale_error) {
  sim::SiteChanges c = sim::ChangedSite();
  c.scale_error = scale_error;
  c.scale_centre_in_map = device_in_map;
  c.radius_m = 9.0;
  c.centre_in_map = device_in_map;
  return c;
}

struct Tally {
  int trials = 0, success = 0, refused = 0, wrong = 0, loose = 0;
  std::vector<double> position_cm, yaw_deg, time_ms;
};

void Print(const char* map, const char* site, Tally& t) {
  std::printf(
      "| %s | %s | %d | %.0f %% | %d | %d | %d | %.2f / %.2f | %.3f / %.3f | %.0f / %.0f |\n", map,
      site, t.trials, 100.0 * t.success / std::max(1, t.trials), t.refused, t.loose, t.wrong,
      Percentile(t.position_cm, 0.5), Percentile(t.position_cm, 0.95), Percentile(t.yaw_deg, 0.5),
      Percentile(t.yaw_deg, 0.95), Percentile(t.time_ms, 0.5), Percentile(t.time_ms, 0.95));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 30;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--trials") == 0) trials = std::max(1, std::atoi(argv[i + 1]));
  }
  std::printf("## Anchor alignment (holonav-bench-alignment --trials %d)\n", trials);
  std::vector<nav::OccupancyGrid> grids;
  for (const char* name : kMaps) {
    auto grid = nav::LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/" + name + ".yaml");
    if (!grid) {
      std::printf("cannot load %s: %s\n", name, grid.error().c_str());
      return 1;
    }
    grids.push_back(*grid);
  }
  for (int variant = 0; variant < 3; ++variant) {
    const bool before = variant > 0;
    std::printf("\n%s\n\n", variant == 0   ? "The aligner now:"
                            : variant == 1 ? "The same trials, the changed-site parts off:"
                                           : "The same trials, the aligner before issue 16 (also "
                                             "searching about the world origin):");
    std::printf(
        "| map | site | trials | success (<= 5 cm, 0.5 deg at the device) | refused | accepted, "
        "5-20 cm / 0.5-2 deg | accepted wrongly (> 20 cm or 2 deg) | position error median / p95 "
        "(cm) | yaw error median / p95 (deg) | time median / p95 (ms) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    const Eigen::Vector4d floor_plane(0, 0, 1, 1.2);
    for (std::size_t m = 0; m < grids.size(); ++m) {
      const nav::OccupancyGrid& grid = grids[m];
      const nav::ChamferField field(grid);
      for (const char* site : {"clean", "changed", "another building"}) {
        const bool changed = std::string(site) != "clean";
        const bool other = std::string(site) == "another building";
        std::mt19937_64 rng(7 + 100 * m);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        Tally tally;
        for (int t = 0; t < trials; ++t) {
          // The scanned building and where the device stands in it.
          const nav::OccupancyGrid& scanned = other ? grids[(m + 1 + t % 2) % grids.size()] : grid;
          const Eigen::Vector2d device_in_map = RandomFreeSpot(scanned, rng, 0.5);
          const Eigen::Vector3d truth(10.0 * (2 * unit(rng) - 1), 10.0 * (2 * unit(rng) - 1),
                                      M_PI * (2 * unit(rng) - 1));
          Eigen::Isometry3d map_T_world = geometry::FromPlanar(truth.x(), truth.y(), truth.z());
          map_T_world.translation().z() = floor_plane[3];
          sim::SpatialMeshOptions mesh_options;
          mesh_options.seed = 1000 + t;
          if (changed) {
            mesh_options.changes = Changed(device_in_map, unit(rng) < 0.5 ? 0.01 : -0.01);
          }
          const auto mesh =
              sim::MakeSpatialMesh(scanned, map_T_world.inverse(Eigen::Isometry), mesh_options);
          const Eigen::Vector2d device_in_world =
              (map_T_world.inverse(Eigen::Isometry) *
               Eigen::Vector3d(device_in_map.x(), device_in_map.y(), 0.0))
                  .head<2>();
          // The guess: the device's spot within 0.9 m, the heading within 18 degrees. For another
          // building the "truth" is meaningless: the guess puts the device on a free spot of this
          // map.
          const Eigen::Vector2d spot = other ? RandomFreeSpot(grid, rng, 0.5) : device_in_map;
          const double r = 0.9 * std::sqrt(unit(rng)), a = 2.0 * M_PI * unit(rng);
          const double yaw = truth.z() + (2.0 * unit(rng) - 1.0) * 18.0 * M_PI / 180.0;
          const Eigen::Vector2d guessed_spot = spot + r * Eigen::Vector2d(std::cos(a), std::sin(a));
          const Eigen::Vector2d t_guess = guessed_spot - Eigen::Rotation2Dd(yaw) * device_in_world;
          nav::AlignmentOptions options;
          options.pivot_in_world = device_in_world;
          options.local_radius_m = 8.0;
          options.local_centre_in_world = device_in_world;
          if (variant == 2) options.pivot_in_world.reset();
          if (before) {
            options.wall_top_m = 0.0;
            options.min_inlier_ratio = 0.5;
            options.distinct_sigmas = 0.0;
            options.scale_prior_sigma = 0.0;
          }
          const nav::AlignmentResult result = nav::Align(
              mesh, floor_plane, field, Eigen::Vector3d(t_guess.x(), t_guess.y(), yaw), options);
          ++tally.trials;
          tally.time_ms.push_back(result.time_ms);
          if (!result.accepted) {
            ++tally.refused;
            continue;
          }
          if (other) {
            ++tally.wrong;
            continue;
          }
          const Eigen::Vector2d estimate = Eigen::Vector2d(result.x, result.y) +
                                           Eigen::Rotation2Dd(result.yaw) * device_in_world;
          const double position_error = (estimate - device_in_map).norm();
          const double yaw_error = std::abs(std::remainder(result.yaw - truth.z(), 2.0 * M_PI));
          tally.position_cm.push_back(100.0 * position_error);
          tally.yaw_deg.push_back(yaw_error * 180.0 / M_PI);
          if (position_error <= 0.05 && yaw_error <= 0.5 * M_PI / 180.0) {
            ++tally.success;
          } else if (position_error <= 0.20 && yaw_error <= 2.0 * M_PI / 180.0) {
            ++tally.loose;
          } else {
            ++tally.wrong;
          }
        }
        Print(kMaps[m], site, tally);
      }
    }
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
