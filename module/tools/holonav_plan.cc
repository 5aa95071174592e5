// holonav-plan: a global plan on a floor map.
//   holonav-plan --map M.yaml|M.map --start x,y --goal x,y
//                [--planner
//                grid|ompl-rrtconnect|ompl-rrtstar|ompl-informedrrtstar|ompl-prmstar|ompl-bitstar]
//                [--robot-radius r] [--cost-weight w] [--time-limit s] [--json]
// Metres for map_server maps (robot radius 0.25 m, Pepper, inflated to 0.55 m); cells for
// MovingAI .map files (x = column, y = row from the top; radius 0, no inflation).
// --cost-weight (grid only): how much the inflation costs count, 0..100; default 3 on
// map_server maps (keeps clear of walls, as the service plans), 0 on .map files. 0 plans the
// shortest path, by jump point search.
// Prints {"found", "reason", "length", "plan_ms", "path": [[x, y], ...]} with --json.
// Exit status: 0 planned (found or not: see "found"), 1 the map could not be read, 2 bad usage.

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "costmap/costmap.h"
#include "map/map_io.h"
#include "planning/grid_planner.h"
#include "planning/ompl_planner.h"
#include "tools/args.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

constexpr const char* kTool = "holonav-plan";
constexpr const char* kUsage =
    "usage: holonav-plan --map M.yaml|M.map --start x,y --goal x,y\n"
    "         [--planner "
    "grid|ompl-rrtconnect|ompl-rrtstar|ompl-informedrrtstar|ompl-prmstar|ompl-bitstar]\n"
    "         [--robot-radius r] [--cost-weight w] [--time-limit s] [--json]\n";

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int Main(int argc, char** argv) {
  auto args = tools::Args::Parse(
      argc, argv, 1,
      {"map", "start", "goal", "planner", "robot-radius", "cost-weight", "time-limit"},
      {"json", "help"});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  if (args->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  auto map_path = args->Required("map");
  if (!map_path) return tools::Usage(kTool, map_path.error(), kUsage);
  auto start = args->Numbers("start", 2);
  if (!start) return tools::Usage(kTool, start.error(), kUsage);
  auto goal = args->Numbers("goal", 2);
  if (!goal) return tools::Usage(kTool, goal.error(), kUsage);
  const bool movingai = EndsWith(*map_path, ".map");
  auto radius = args->Number("robot-radius", movingai ? 0.0 : 0.25);
  if (!radius || *radius < 0.0)
    return tools::Usage(kTool, "--robot-radius must be a number >= 0", kUsage);
  // Bounded so a path's fixed-point cost cannot overflow (grid_planner.cc).
  auto cost_weight =
      args->Number("cost-weight", movingai ? 0.0 : nav::GridPlannerOptions{}.cost_weight);
  if (!cost_weight || *cost_weight < 0.0 || *cost_weight > 100.0)
    return tools::Usage(kTool, "--cost-weight must be a number from 0 to 100", kUsage);
  auto time_limit = args->Number("time-limit", 1.0);
  if (!time_limit || *time_limit <= 0.0)
    return tools::Usage(kTool, "--time-limit must be a number > 0", kUsage);
  const std::string planner = args->Get("planner", "grid");
  const auto ompl_type = nav::OmplPlannerFromName(planner);
  if (planner != "grid" && !ompl_type)
    return tools::Usage(kTool, "unknown --planner \"" + planner + "\"", kUsage);

  auto grid = movingai ? nav::LoadMovingAiMap(*map_path) : nav::LoadMapServerMap(*map_path);
  if (!grid) {
    std::cerr << "holonav-plan: " << grid.error() << "\n";
    return 1;
  }
  nav::CostmapOptions costmap_options;
  costmap_options.inscribed_radius_m = *radius;
  costmap_options.inflation_radius_m = movingai ? *radius : std::max(*radius, 0.55);
  if (Status s = costmap_options.Validate(); !s.ok) return tools::Usage(kTool, s.message, kUsage);
  const nav::Costmap costmap(*grid, costmap_options);

  // MovingAI coordinates are cell indices from the top-left; the grid's are metres from the
  // bottom-left with cell centres at +0.5.
  auto to_map = [&](double x, double y) -> Eigen::Vector2d {
    if (!movingai) return {x, y};
    return {x + 0.5, grid->height - 1 - y + 0.5};
  };
  auto from_map = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    if (!movingai) return p;
    return {p.x() - 0.5, grid->height - 1 - (p.y() - 0.5)};
  };
  const Eigen::Vector2d from = to_map((*start)[0], (*start)[1]);
  const Eigen::Vector2d to = to_map((*goal)[0], (*goal)[1]);
  nav::Plan plan;
  if (planner == "grid") {
    nav::GridPlannerOptions options;
    options.cost_weight = *cost_weight;
    nav::GridPlanner grid_planner(costmap, options);
    plan = grid_planner.PlanPath(from, to);
  } else {
    nav::OmplPlanOptions options;
    options.time_limit_s = *time_limit;
    plan = nav::PlanWithOmpl(costmap, *ompl_type, from, to, options);
  }
  nlohmann::json path = nlohmann::json::array();
  for (const Eigen::Vector2d& p : plan.path) {
    const Eigen::Vector2d q = from_map(p);
    path.push_back({q.x(), q.y()});
  }
  if (args->Has("json")) {
    std::cout << nlohmann::json{{"found", plan.found()},
                                {"reason", plan.found() ? "" : plan.reason},
                                {"length", plan.length},
                                {"plan_ms", plan.plan_ms},
                                {"path", path}}
                     .dump()
              << "\n";
  } else if (plan.found()) {
    std::printf("%s: found a path of %.3f %s (%zu waypoints) in %.2f ms\n", planner.c_str(),
                plan.length, movingai ? "cells" : "m", plan.path.size(), plan.plan_ms);
  } else {
    std::printf("%s: no path: %s (%.2f ms)\n", planner.c_str(), plan.reason.c_str(), plan.plan_ms);
  }
  return 0;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
