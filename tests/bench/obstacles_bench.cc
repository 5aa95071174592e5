// holonav-bench-obstacles: the live obstacle layer's cost per laser frame (45 rays, a person
// 1.5 m ahead on the path: AddRays + Apply, the windowed re-inflation included), and replanning
// after it is marked, side by side with a plan from scratch (a new planner: jump-point bits and
// landmarks built again) and with landmarks rebuilt on the layer's costs, on the maps given:
//   holonav-bench-obstacles MAP.yaml START_X,START_Y GOAL_X,GOAL_Y [...]
// (60 frames along the path each; medians and p95 in milliseconds).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "costmap/costmap.h"
#include "costmap/obstacle_layer.h"
#include "map/map_io.h"
#include "planning/grid_planner.h"
using namespace holonav;
namespace {
double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double Pct(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * v.size()))];
}
}  // namespace

int main(int argc, char** argv) {
  for (int m = 1; m < argc; m += 3) {
    auto map = nav::LoadMapServerMap(argv[m]);
    if (!map.ok()) {
      std::printf("%s\n", map.error().c_str());
      return 1;
    }
    const Eigen::Vector2d start(std::atof(argv[m + 1]), 0), goal(0, 0);
    double sx, sy, gx, gy;
    std::sscanf(argv[m + 1], "%lf,%lf", &sx, &sy);
    std::sscanf(argv[m + 2], "%lf,%lf", &gx, &gy);
    nav::CostmapOptions co;
    co.inscribed_radius_m = 0.35;
    nav::Costmap costmap(*map, co);
    nav::GridPlanner planner(costmap);
    nav::Plan first = planner.PlanPath({sx, sy}, {gx, gy});
    if (!first.found()) {
      std::printf("no plan %s\n", first.reason.c_str());
      return 1;
    }
    nav::ObstacleLayer layer(costmap);
    std::mt19937 rng(1);
    std::vector<double> frame_ms, replan_ms, scratch_ms, rebuild_ms;
    for (int k = 0; k < 60; ++k) {
      // The robot on the path, a person 1.5 m ahead on it: 45 rays, the middle five hit them.
      const size_t i = std::min(first.path.size() - 2, size_t(k * first.path.size() / 60));
      const Eigen::Vector2d p = first.path[i], d = (first.path[i + 1] - p).normalized();
      std::vector<nav::ObstacleRay> rays;
      const double yaw = std::atan2(d.y(), d.x());
      for (int r = 0; r < 45; ++r) {
        const double a = yaw + (r - 22) * (4.0 * M_PI / 180.0) * 1.5;
        const Eigen::Vector2d dir(std::cos(a), std::sin(a));
        nav::ObstacleRay ray{p, p + (std::abs(r - 22) <= 2 ? 1.5 : 3.0) * dir,
                             std::abs(r - 22) <= 2};
        ray.width_rad = 4.0 * M_PI / 180.0;
        rays.push_back(ray);
      }
      double t0 = Now();
      layer.AddRays(rays, k * 0.15);
      layer.Apply(k * 0.15);
      frame_ms.push_back(1e3 * (Now() - t0));
      t0 = Now();
      nav::Plan re = planner.PlanPath(p, {gx, gy});
      replan_ms.push_back(1e3 * (Now() - t0));
      if (k % 10 == 0) {
        t0 = Now();
        nav::GridPlanner fresh(costmap);  // from scratch: runs bits + landmarks built again
        nav::Plan f = fresh.PlanPath(p, {gx, gy});
        scratch_ms.push_back(1e3 * (Now() - t0));
        nav::Costmap copy = costmap;  // the landmarks rebuilt on the layer's costs
        copy.Reinflate();
        nav::GridPlanner rebuilt(copy);
        t0 = Now();
        rebuilt.PlanPath(p, {gx, gy});
        rebuild_ms.push_back(1e3 * (Now() - t0));
        (void)f;
      }
      (void)re;
    }
    std::printf(
        "%s cells %d: layer frame median %.3f ms p95 %.3f | replan median %.1f p95 %.1f ms | from "
        "scratch median %.1f p95 %.1f ms | landmark rebuild+plan median %.1f p95 %.1f ms\n",
        argv[m], map->width * map->height, Pct(frame_ms, 0.5), Pct(frame_ms, 0.95),
        Pct(replan_ms, 0.5), Pct(replan_ms, 0.95), Pct(scratch_ms, 0.5), Pct(scratch_ms, 0.95),
        Pct(rebuild_ms, 0.5), Pct(rebuild_ms, 0.95));
  }
}
