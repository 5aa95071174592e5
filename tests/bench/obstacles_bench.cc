// holonav-bench-obstacles: the live obstacle layer's cost per laser frame (45 rays, a person
// 1.5 m ahead on the path: AddRays + Apply, the windowed re-inflation included), and replanning
// after it is marked, side by side with a plan from scratch (a new planner: jump-point bits and
// landmarks built again) and with landmarks rebuilt on the layer's costs, on the maps given:
//   holonav-bench-obstacles MAP.yaml START_X,START_Y GOAL_X,GOAL_Y [...]
// (60 frames along the path each; medians and p95 in milliseconds). Then the whole control cycle
// as the service runs it (the lasers read from ALMemory and decoded, the frame added to the layer,
// the layer applied, the navigator's step: the path check, a replan when it is closed, DWA),
// driving the simulated Pepper from start to goal while four people cross the path (the first
// drive's cycles, then each cycle's least time over that drive and two more). With
// HOLONAV_BENCH_SLOWEST set, also the ten cycles of the largest least time: when, and the first
// drive's parts (the frame read and added, UpdateLayer, Step).
//   holonav-bench-obstacles --gap-sweep willow.yaml
// drives past willow's last-room door 49 times, a person stepping by its jamb at another time
// each (GapSweep): how many drives touch them.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "costmap/costmap.h"
#include "costmap/obstacle_layer.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "planning/grid_planner.h"
#include "sdk/base_sensors.h"
#include "sdk/sim/sim_base_sensors.h"
#include "sdk/sim/sim_memory.h"
#include "sdk/sim/sim_pepper.h"
#include "sdk/sim/site_obstacles.h"
#include "service/navigator.h"
using namespace holonav;
namespace {
double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double Pct(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * v.size()))];
}
/// How far the map is free from p along the unit direction (up to max_m).
double FreeRun(const nav::OccupancyGrid& map, const Eigen::Vector2d& p, const Eigen::Vector2d& dir,
               double max_m) {
  for (double d = 0.0; d <= max_m; d += 0.5 * map.resolution) {
    const auto c = map.CellAt(p.x() + d * dir.x(), p.y() + d * dir.y());
    if (!c || map.At(*c) != nav::kFree) return d;
  }
  return max_m;
}

/// What one drive did: each control cycle's work in milliseconds (the simulation's own
/// stepping left out), split by whether it took a plan (a new path taken or not: while the way
/// is closed the robot plans again every second, and a way round is planned to be weighed);
/// the searches themselves, which run on the planner's thread between cycles (search_ms; in
/// the service a cycle waits for one only if it outlasts the 0.1 s control period, here the
/// bench waits for it before it times the next cycle); how it ended, when, and the touches.
struct DriveResult {
  std::vector<double> plan_ms, other_ms, search_ms;
  std::vector<double> cycle_ms;  ///< every cycle's, in the cycles' order
  /// Every cycle's parts (ms): the frame read and added to the layer, UpdateLayer, Step.
  std::vector<std::array<double, 3>> part_ms;
  std::vector<double> cycle_s;  ///< every cycle's robot time
  const char* result = "did not finish";
  double end_s = 0.0;
  int collisions = 0;
  Eigen::Vector2d touched_at = Eigen::Vector2d::Constant(NAN);  ///< where the first touch was
};

/// Drives the simulated Pepper from `start` (map frame, yaw) to `goal` among `people`, the
/// control cycle as the service runs it, for at most `timeout_s` of robot time; stops at the
/// first touch.
DriveResult Drive(const nav::OccupancyGrid& map, const sim::SiteObstaclesOptions& people,
                  const Eigen::Vector3d& start, const Eigen::Vector2d& goal, double timeout_s) {
  DriveResult out;
  sim::SiteObstacles obstacles(people);
  sim::SimMemory memory;
  sim::SimPepperOptions po;
  po.initial_map_pose = start;
  sim::SimPepper* pepper_ptr = nullptr;
  po.is_occupied = [&](double x, double y) {
    const auto c = map.CellAt(x, y);
    return !c || map.At(*c) != nav::kFree ||
           obstacles.Occupied(Eigen::Vector2d(x, y), pepper_ptr->Now());
  };
  sim::SimPepper pepper(po, memory);
  pepper_ptr = &pepper;
  sim::SimBaseSensors sensors({}, sdk::BaseSensorSpec{}, map, &obstacles, pepper, memory);
  const sim::SiteObstacles::Walkable walkable = sim::OnFreeFloor(map);
  pepper.AddStepListener([&](double now) {
    // People wait for the robot, give way and step round it, as on the simulated site
    // (sim::SimSite).
    obstacles.StepWalkers(pepper.StepSeconds(), geometry::ToPlanar(pepper.TrueMapTFoot()).head<2>(),
                          0.8, walkable);
    sensors.OnStep(now);
  });
  pepper.wakeUp();
  nav::CostmapOptions co;
  co.inscribed_radius_m = 0.35;
  service::Navigator navigator(map, co, nav::DwaOptions{});
  auto pose = [&] { return geometry::ToPlanar(pepper.TrueMapTFoot()); };
  if (!navigator.Start(pose().head<2>(), Eigen::Vector3d(goal.x(), goal.y(), 0.0)).ok()) {
    out.result = "no plan";
    return out;
  }
  std::vector<double> last_values;
  while (pepper.Now() < timeout_s && pepper.CollisionCount() == 0) {
    const std::vector<double> v = pepper.getRobotVelocity();
    const Eigen::Vector3d velocity(v[0], v[1], v[2]);
    navigator.FinishPlanning();  // the control period the search has in the service
    const double t0 = Now();
    auto values = sdk::ReadBaseSensorValues(memory);
    if (values.ok() && *values != last_values) {  // a new frame (the service's test)
      last_values = *values;
      auto scan = sdk::DecodeBaseScan(*values, {});
      if (scan.ok()) navigator.AddBaseScan(*scan, pose(), velocity, pepper.Now());
    }
    const double t1 = Now();
    navigator.UpdateLayer(pepper.Now());
    const double t2 = Now();
    const int plans_before = navigator.Replans();
    const auto cycle = navigator.Step(pose(), velocity, pepper.Now(), 0.35);
    const double t3 = Now();
    const double ms = 1e3 * (t3 - t0);
    out.cycle_ms.push_back(ms);
    out.part_ms.push_back({1e3 * (t1 - t0), 1e3 * (t2 - t1), 1e3 * (t3 - t2)});
    out.cycle_s.push_back(pepper.Now());
    const bool took_plan = navigator.Replans() != plans_before;
    (took_plan ? out.plan_ms : out.other_ms).push_back(ms);
    if (took_plan) out.search_ms.push_back(1e3 * navigator.LastPlanSeconds());
    if (cycle.kind == service::Navigator::Cycle::Kind::kGoalReached) {
      out.result = "reached";
      break;
    }
    if (cycle.kind == service::Navigator::Cycle::Kind::kBlocked) {
      out.result = "blocked";
      break;
    }
    if (cycle.kind == service::Navigator::Cycle::Kind::kMove) {
      pepper.move(cycle.command.vx, cycle.command.vy, cycle.command.wz);
    } else {
      pepper.stopMove();
    }
    pepper.Advance(0.1);
  }
  out.end_s = pepper.Now();
  out.collisions = pepper.CollisionCount();
  if (out.collisions > 0) {
    out.result = "collision";
    out.touched_at = pose().head<2>();
  }
  return out;
}

/// Drives from the path's start to its end among four people crossing it; prints the cost of
/// each control cycle's work.
void DriveCycles(const nav::OccupancyGrid& map, const std::vector<Eigen::Vector2d>& path,
                 const char* name) {
  sim::SiteObstaclesOptions people;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 4; ++k) {
    const std::size_t i = path.size() / 5 * (k + 1);
    const Eigen::Vector2d d = (path[std::min(i + 1, path.size() - 1)] - path[i - 1]).normalized();
    const Eigen::Vector2d n(-d.y(), d.x());
    sim::Walker w;
    w.waypoints = {path[i] + std::max(0.0, FreeRun(map, path[i], n, 2.5) - 0.3) * n,
                   path[i] - std::max(0.0, FreeRun(map, path[i], -n, 2.5) - 0.3) * n};
    w.speed_mps = 0.5 + 0.9 * unit(rng);
    w.pause_s = 1.0 + 3.0 * unit(rng);
    w.start_s = 20.0 * unit(rng);
    people.walkers.push_back(w);
  }
  const Eigen::Vector2d d0 = path[1] - path[0];
  const Eigen::Vector3d start(path[0].x(), path[0].y(), std::atan2(d0.y(), d0.x()));
  const DriveResult r = Drive(map, people, start, path.back(), 900.0);
  // The same drive twice more (the bench waits for each search, so it makes the same choices
  // cycle by cycle): each cycle's least time of the three is its work without the host's
  // one-off interruptions (a cycle 2x its p99 in one run only, on this virtual machine; the
  // thread's CPU time counts those too).
  std::vector<double> least = r.cycle_ms;
  bool same_drive = true;
  for (int again = 0; again < 2; ++again) {
    const DriveResult rerun = Drive(map, people, start, path.back(), 900.0);
    same_drive = same_drive && rerun.cycle_ms.size() == least.size() && rerun.end_s == r.end_s;
    for (std::size_t k = 0; same_drive && k < least.size(); ++k)
      least[k] = std::min(least[k], rerun.cycle_ms[k]);
  }
  if (std::getenv("HOLONAV_BENCH_SLOWEST") && same_drive) {  // where the slowest cycles go
    std::vector<std::size_t> order(least.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return least[a] > least[b]; });
    for (std::size_t j = 0; j < std::min<std::size_t>(10, order.size()); ++j) {
      const std::size_t k = order[j];
      std::printf(
          "%s slow cycle %zu at %.1f s: least %.3f ms; first drive: frame %.3f, layer "
          "%.3f, step %.3f ms\n",
          name, k, r.cycle_s[k], least[k], r.part_ms[k][0], r.part_ms[k][1], r.part_ms[k][2]);
    }
  }
  std::vector<double> all = r.plan_ms;
  all.insert(all.end(), r.other_ms.begin(), r.other_ms.end());
  auto stats = [](const std::vector<double>& v) {
    if (v.empty()) return std::string("none");
    const auto over = std::count_if(v.begin(), v.end(), [](double ms) { return ms > 2.0; });
    char text[96];
    std::snprintf(text, sizeof text, "median %.3f p95 %.3f p99 %.3f max %.3f ms, %td over 2 ms",
                  Pct(v, 0.5), Pct(v, 0.95), Pct(v, 0.99), Pct(v, 1.0), over);
    return std::string(text);
  };
  std::printf(
      "%s whole control cycle (lasers read + layer + path check + DWA), %s after %.0f s, %d "
      "collisions: all %zu cycles: %s | the %zu that took a plan (a path taken or not): %s | "
      "the %zu others: %s | the searches, on the planner's thread: %s | each cycle's least of "
      "3 drives: %s\n",
      name, r.result, r.end_s, r.collisions, all.size(), stats(all).c_str(), r.plan_ms.size(),
      stats(r.plan_ms).c_str(), r.other_ms.size(), stats(r.other_ms).c_str(),
      stats(r.search_ms).c_str(), same_drive ? stats(least).c_str() : "none (the drives differed)");
}

/// Willow's last-room doorway, where two demo runs of seed 15 touched a person: the robot
/// comes from the east along the corridor and turns south past a door's jamb; a person walks
/// towards the jamb from the west at 1.03 m/s and stands beside it 3.7 s (the demo's walker),
/// starting at each of 0, 0.25, ..., 12 s. Prints how many drives touched them, and where.
void GapSweep(const nav::OccupancyGrid& willow) {
  int touched = 0, reached = 0, runs = 0;
  std::string which;
  for (int k = 0; k <= 48; ++k) {
    sim::SiteObstaclesOptions people;
    sim::Walker w;
    w.waypoints = {{20.83, 23.92}, {23.13, 22.93}};
    w.speed_mps = 1.03;
    w.pause_s = 3.7;
    w.start_s = 0.25 * k;
    people.walkers.push_back(w);
    const DriveResult r = Drive(willow, people, {27.5, 22.8, 2.78}, {25.0, 18.07}, 120.0);
    ++runs;
    reached += std::string(r.result) == "reached" ? 1 : 0;
    if (r.collisions > 0) {
      ++touched;
      char text[96];
      std::snprintf(text, sizeof text, " [start %.2f s: at (%.2f, %.2f)]", w.start_s,
                    r.touched_at.x(), r.touched_at.y());
      which += text;
    }
  }
  std::printf(
      "willow's last-room doorway, a person standing by the jamb in the lasers' gap: "
      "%d drives, %d reached, %d touched%s\n",
      runs, reached, touched, which.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--gap-sweep") {
    auto willow = nav::LoadMapServerMap(argv[2]);
    if (!willow.ok()) {
      std::printf("%s\n", willow.error().c_str());
      return 1;
    }
    GapSweep(*willow);
    return 0;
  }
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
    DriveCycles(*map, first.path, argv[m]);
  }
}
