// holonav-bench-nav: global planners and DWA (issue: nav).
//   holonav-bench-nav [--ompl-per-map N] [--ompl-real-pairs N] [--ompl-limit s]
// 1. MovingAI: every scenario of shared/data/movingai with the grid planner; a sample of
//    N per map (evenly spread over the scenario list, so over the buckets) with each OMPL
//    planner at a 1 s limit. Validity is checked independently of the planners: each segment is
//    sampled every 1/32 cell and, at every sample, all cells touching the point (four at a
//    corner) must be passable: no blocked cell crossed, no blocked corner cut.
// 2. Real maps (willow, depot, warehouse), Pepper's radius (0.25 m, inflated to 0.55 m),
//    100 random start/goal pairs on traversable cells (seed 33): grid time and length, both
//    cost-aware (what HoloNav drives) and shortest (cost weight 0: the objective OMPL minimises);
//    for the first N pairs, each OMPL planner's time to reach a path within 5 % of the shortest
//    grid path's length (an optimising planner stops at that length; RRTConnect is simplified).
// 3. DWA: one control cycle at 20 x 10 x 20 samples on willow.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "costmap/costmap.h"
#include "dwa/dwa_controller.h"
#include "map/map_io.h"
#include "planning/grid_planner.h"
#include "planning/ompl_planner.h"
#include "planning/run_bits.h"
#include "stats.h"

namespace holonav::nav {
namespace {

const std::string kData = HOLONAV_SHARED_DATA;

using bench::Percentile;

bool Passable(const OccupancyGrid& g, int x, int y) {
  return g.Contains({x, y}) && g.At({x, y}) == kFree;
}

/// Independent validity check of a segment in cell coordinates (metres on a resolution-1 map).
bool ValidSegment(const OccupancyGrid& g, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() * 32.0)));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
    for (double ex : {-1e-7, 1e-7}) {
      for (double ey : {-1e-7, 1e-7}) {
        if (!Passable(g, static_cast<int>(std::floor(p.x() + ex)),
                      static_cast<int>(std::floor(p.y() + ey))))
          return false;
      }
    }
  }
  return true;
}

bool ValidPath(const OccupancyGrid& g, const std::vector<Eigen::Vector2d>& path) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!ValidSegment(g, path[i - 1], path[i])) return false;
  }
  return true;
}

const OmplPlannerType kOmpl[] = {OmplPlannerType::kRRTConnect, OmplPlannerType::kRRTStar,
                                 OmplPlannerType::kInformedRRTStar, OmplPlannerType::kPRMStar,
                                 OmplPlannerType::kBITStar};

void MovingAi(int ompl_per_map, double ompl_limit) {
  const char* maps[] = {"arena", "den520d", "lak303d", "8room_000", "Berlin_0_256"};
  std::printf(
      "### MovingAI (every scenario with the grid planner; %d per map with OMPL at %.1f s)\n\n",
      ompl_per_map, ompl_limit);
  std::printf(
      "| map | planner | problems | found | valid | raw = optimal (max abs diff) | smoothed / "
      "optimal (median, max) | time median (ms) | time p95 (ms) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> all_times, all_a_star_times;
  std::size_t total = 0, total_found = 0, total_valid = 0;
  for (const char* name : maps) {
    auto grid = LoadMovingAiMap(kData + "/movingai/" + name + ".map");
    auto problems = LoadMovingAiScenarios(kData + "/movingai/" + name + ".map.scen");
    if (!grid || !problems) {
      std::printf("| %s | cannot load: %s |\n", name,
                  (grid ? problems.error() : grid.error()).c_str());
      continue;
    }
    CostmapOptions o;
    o.inscribed_radius_m = 0.0;
    o.inflation_radius_m = 0.0;
    const Costmap costmap(*grid, o);
    // Cost weight 0 (every free cell costs the same here): jump point search, and plain A* on
    // the same problems for comparison.
    for (const bool jump_points : {true, false}) {
      GridPlanner planner(costmap, {0.0, 1.0, true, jump_points});
      std::vector<double> times, ratios;
      std::size_t found = 0, valid = 0;
      double max_diff = 0.0, max_ratio = 0.0;
      for (const MovingAiProblem& p : *problems) {
        const Plan plan = planner.PlanCells(MovingAiToCell(*grid, p.start_x, p.start_y),
                                            MovingAiToCell(*grid, p.goal_x, p.goal_y));
        times.push_back(plan.plan_ms);
        if (!plan.found()) continue;
        ++found;
        valid += ValidPath(*grid, plan.path) && plan.length <= plan.raw_length + 1e-9;
        max_diff = std::max(max_diff, std::abs(plan.raw_length - p.optimal_length));
        const double ratio = p.optimal_length > 0 ? plan.length / p.optimal_length : 1.0;
        ratios.push_back(ratio);
        max_ratio = std::max(max_ratio, ratio);
      }
      if (jump_points) {
        total += problems->size();
        total_found += found;
        total_valid += valid;
        all_times.insert(all_times.end(), times.begin(), times.end());
      } else {
        all_a_star_times.insert(all_a_star_times.end(), times.begin(), times.end());
      }
      std::printf("| %s | %s | %zu | %.1f %% | %.1f %% | %.2g | %.4f, %.4f | %.3f | %.3f |\n", name,
                  jump_points ? "grid (jump points)" : "grid (A*)", problems->size(),
                  100.0 * found / problems->size(), 100.0 * valid / std::max<std::size_t>(1, found),
                  max_diff, Percentile(ratios, 0.5), max_ratio, Percentile(times, 0.5),
                  Percentile(times, 0.95));
    }
    // OMPL on an even sample of the problems.
    for (OmplPlannerType type : kOmpl) {
      if (ompl_per_map <= 0) break;
      std::vector<double> t, r;
      std::size_t f = 0, v = 0, n = 0;
      for (int k = 0; k < ompl_per_map; ++k) {
        const MovingAiProblem& p = (*problems)[k * problems->size() / ompl_per_map];
        if (p.optimal_length <= 0) continue;
        ++n;
        OmplPlanOptions options;
        options.time_limit_s = ompl_limit;
        const Cell s = MovingAiToCell(*grid, p.start_x, p.start_y),
                   g = MovingAiToCell(*grid, p.goal_x, p.goal_y);
        const Plan plan =
            PlanWithOmpl(costmap, type, {s.x + 0.5, s.y + 0.5}, {g.x + 0.5, g.y + 0.5}, options);
        t.push_back(plan.plan_ms);
        if (!plan.found()) continue;
        ++f;
        v += ValidPath(*grid, plan.path);
        r.push_back(plan.length / p.optimal_length);
      }
      std::printf("| %s | %s | %zu | %.1f %% | %.1f %% | - | %.4f, %.4f | %.1f | %.1f |\n", name,
                  OmplPlannerName(type), n, 100.0 * f / std::max<std::size_t>(1, n),
                  100.0 * v / std::max<std::size_t>(1, f), Percentile(r, 0.5),
                  r.empty() ? NAN : *std::max_element(r.begin(), r.end()), Percentile(t, 0.5),
                  Percentile(t, 0.95));
      std::fflush(stdout);
    }
  }
  std::printf(
      "\nGrid planner (jump points) over all %zu MovingAI scenarios: found %.1f %%, valid %.1f "
      "%%, time median %.3f ms, p95 %.3f ms; plain A* on the same: median %.3f ms, p95 %.3f "
      "ms.\n\n",
      total, 100.0 * total_found / total,
      100.0 * total_valid / std::max<std::size_t>(1, total_found), Percentile(all_times, 0.5),
      Percentile(all_times, 0.95), Percentile(all_a_star_times, 0.5),
      Percentile(all_a_star_times, 0.95));
}

void RealMaps(int ompl_pairs, double ompl_limit) {
  const char* maps[] = {"willow-2010-02-18-0.10", "depot", "warehouse"};
  std::printf(
      "### Real maps (Pepper's radius; 100 random pairs, seed 33; OMPL on the first %d solved "
      "pairs)\n\n",
      ompl_pairs);
  std::printf(
      "| map | cells | planner | found | time median (ms) | time p95 (ms) | length median (m) | "
      "reached <= 1.05 x grid length |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const char* name : maps) {
    auto grid = LoadMapServerMap(kData + "/maps/" + name + ".yaml");
    if (!grid) {
      std::printf("| %s | cannot load: %s |\n", name, grid.error().c_str());
      continue;
    }
    const Costmap costmap(*grid, CostmapOptions{});
    std::vector<Cell> free_cells;
    for (int y = 0; y < grid->height; ++y) {
      for (int x = 0; x < grid->width; ++x) {
        if (costmap.Traversable({x, y})) free_cells.push_back({x, y});
      }
    }
    std::mt19937_64 rng(33);
    std::uniform_int_distribution<std::size_t> pick(0, free_cells.size() - 1);
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;
    for (int i = 0; i < 100; ++i)
      pairs.push_back(
          {grid->CellCenter(free_cells[pick(rng)]), grid->CellCenter(free_cells[pick(rng)])});
    // The grid planner cost-aware (keeps clear of walls: what HoloNav drives, by default with
    // jump points and landmarks) and for the shortest path (cost weight 0, the objective OMPL's
    // planners minimise), with and without each speed-up, on the same pairs. OMPL is compared
    // with the shortest, on its length.
    struct Variant {
      const char* label;
      GridPlanner planner;
      std::vector<double> times, lengths;
    };
    Variant variants[] = {
        {"jump points and landmarks, cost-aware", GridPlanner(costmap), {}, {}},
        {"jump points, cost-aware", GridPlanner(costmap, {3.0, 1.0, true, true, 0}), {}, {}},
        {"A*, cost-aware", GridPlanner(costmap, {3.0, 1.0, true, false, 0}), {}, {}},
        {"jump points, shortest", GridPlanner(costmap, {0.0, 1.0, true, true, 0}), {}, {}},
        {"A*, shortest", GridPlanner(costmap, {0.0, 1.0, true, false, 0}), {}, {}}};
    Variant& shortest = variants[3];
    // The jump points' run bitmaps are built once for a costmap (and after each change of it):
    // timed apart (both kinds), then built in the planners before the queries.
    double build_ms[2];
    for (const bool costs_count : {false, true}) {
      const auto build_start = std::chrono::steady_clock::now();
      RunBits runs;
      runs.Update(costmap, costs_count);
      build_ms[costs_count] =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - build_start)
              .count();
    }
    // The landmarks likewise (4, the default, with the default cost weight's step costs).
    const auto landmarks_start = std::chrono::steady_clock::now();
    variants[0].planner.PlanPath(pairs[0].first, pairs[0].first);
    const double landmarks_ms = std::chrono::duration<double, std::milli>(
                                    std::chrono::steady_clock::now() - landmarks_start)
                                    .count();
    for (Variant& v : variants) v.planner.PlanPath(pairs[0].first, pairs[0].first);
    std::vector<std::pair<std::size_t, double>> solved;  // pair index, shortest grid length
    std::vector<double> solved_times;                    // the shortest grid's, for those pairs
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      for (Variant& v : variants) {
        const Plan plan = v.planner.PlanPath(pairs[i].first, pairs[i].second);
        v.times.push_back(plan.plan_ms);
        if (plan.found()) v.lengths.push_back(plan.length);
        if (&v == &shortest && plan.found()) {
          solved.push_back({i, plan.length});
          solved_times.push_back(plan.plan_ms);
        }
      }
    }
    std::printf(
        "| %s | %d | built once a costmap: run bitmaps %.1f ms (shortest), %.1f ms (cost-aware); "
        "4 landmarks %.0f ms (with the bitmaps) | | | | | |\n",
        name, grid->width * grid->height, build_ms[0], build_ms[1], landmarks_ms);
    for (const Variant& v : variants) {
      std::printf("| %s | | grid (%s) | %zu / 100 | %.3f | %.3f | %.2f | - |\n", name, v.label,
                  v.lengths.size(), Percentile(v.times, 0.5), Percentile(v.times, 0.95),
                  Percentile(v.lengths, 0.5));
    }
    // The grid's median on the pairs OMPL runs on, for the ratio.
    std::vector<double> ompl_pair_times(
        solved_times.begin(),
        solved_times.begin() + std::min<std::size_t>(solved_times.size(), std::max(0, ompl_pairs)));
    double fastest_ompl = INFINITY;
    const char* fastest_name = "";
    for (OmplPlannerType type : kOmpl) {
      if (ompl_pairs <= 0) break;
      std::vector<double> t, l;
      std::size_t reached = 0, n = 0;
      for (std::size_t k = 0; k < solved.size() && static_cast<int>(n) < ompl_pairs; ++k, ++n) {
        OmplPlanOptions options;
        options.time_limit_s = ompl_limit;
        options.length_threshold_m = 1.05 * solved[k].second;
        const Plan plan = PlanWithOmpl(costmap, type, pairs[solved[k].first].first,
                                       pairs[solved[k].first].second, options);
        const bool ok = plan.found() && plan.length <= 1.05 * solved[k].second;
        reached += ok;
        t.push_back(ok ? plan.plan_ms : 1000.0 * ompl_limit);  // not reached: counted at the limit
        if (plan.found()) l.push_back(plan.length);
      }
      const double median = Percentile(t, 0.5);
      if (median < fastest_ompl) {
        fastest_ompl = median;
        fastest_name = OmplPlannerName(type);
      }
      std::printf("| %s | | %s | %zu / %zu | %.1f | %.1f | %.2f | %zu / %zu |\n", name,
                  OmplPlannerName(type), l.size(), n, median, Percentile(t, 0.95),
                  Percentile(l, 0.5), reached, n);
      std::fflush(stdout);
    }
    if (ompl_pairs > 0) {
      std::printf(
          "| %s | | **grid (jump points) vs fastest OMPL (%s), same pairs** | | **%.1fx faster** "
          "(median) | | | "
          "|\n",
          name, fastest_name, fastest_ompl / Percentile(ompl_pair_times, 0.5));
    }
  }
  std::printf("\n");
}

void DwaCycle() {
  auto grid = LoadMapServerMap(kData + "/maps/willow-2010-02-18-0.10.yaml");
  const Costmap costmap(*grid, CostmapOptions{});
  GridPlanner planner(costmap);
  const Plan plan = planner.PlanPath({33.0, 29.0}, {25.0, 18.0});
  DwaController dwa(costmap);
  dwa.SetPath(plan.path, 0.0);
  std::vector<double> micros;
  int evaluated = 0;
  for (std::size_t i = 0; i + 1 < plan.path.size(); ++i) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector2d p = plan.path[i] + (plan.path[i + 1] - plan.path[i]) * (k / 20.0);
      const Eigen::Vector2d d = (plan.path[i + 1] - plan.path[i]).normalized();
      const auto start = std::chrono::steady_clock::now();
      const DwaCommand c =
          dwa.Compute({p.x(), p.y(), std::atan2(d.y(), d.x())}, {0.3, 0.0, 0.1}, true);
      micros.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
              .count());
      evaluated = std::max(evaluated, c.evaluated);
    }
  }
  std::printf("### DWA cycle (20 x 10 x 20 samples, 1.5 s roll-outs at 0.1 s, willow)\n\n");
  std::printf(
      "%zu cycles along a 20 m path, up to %d samples a cycle: median %.0f us, p95 %.0f us, max "
      "%.0f us\n\n",
      micros.size(), evaluated, Percentile(micros, 0.5), Percentile(micros, 0.95),
      *std::max_element(micros.begin(), micros.end()));
}

}  // namespace
}  // namespace holonav::nav

int main(int argc, char** argv) {
  int ompl_per_map = 10, ompl_pairs = 20;
  double ompl_limit = 1.0;
  bool skip_ompl = false, skip_movingai = false;
  for (int i = 1; i < argc; ++i) {
    if (i + 1 < argc && std::strcmp(argv[i], "--ompl-per-map") == 0)
      ompl_per_map = std::atoi(argv[i + 1]);
    if (i + 1 < argc && std::strcmp(argv[i], "--ompl-real-pairs") == 0)
      ompl_pairs = std::atoi(argv[i + 1]);
    if (i + 1 < argc && std::strcmp(argv[i], "--ompl-limit") == 0)
      ompl_limit = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--no-ompl") == 0) skip_ompl = true;
    if (std::strcmp(argv[i], "--no-movingai") == 0) skip_movingai = true;
  }
  if (skip_ompl) ompl_per_map = ompl_pairs = 0;
  std::printf(
      "## Navigation (holonav-bench-nav --ompl-per-map %d --ompl-real-pairs %d --ompl-limit "
      "%.1f)\n\n",
      ompl_per_map, ompl_pairs, ompl_limit);
  holonav::nav::DwaCycle();
  if (!skip_movingai) holonav::nav::MovingAi(ompl_per_map, ompl_limit);
  holonav::nav::RealMaps(ompl_pairs, ompl_limit);
  return 0;
}
