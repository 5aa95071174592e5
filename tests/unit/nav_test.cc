// Navigation: MovingAI maps, inflation against the Nav2 formula, planner optimality and
// validity, expected failures as statuses, OMPL planners, and DWA on the simulated Pepper.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "costmap/costmap.h"
#include "dwa/dwa_controller.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "planning/background_planner.h"
#include "planning/grid_planner.h"
#include "planning/ompl_planner.h"
#include "planning/run_bits.h"
#include "planning/segment.h"
#include "sdk/sim/sim_memory.h"
#include "sdk/sim/sim_pepper.h"
#include "test_dir.h"

namespace holonav::nav {
namespace {

const std::string kData = HOLONAV_SHARED_DATA;

/// A grid from rows of text ('#' blocked, '.' free), row 0 of the text at the TOP.
OccupancyGrid Grid(const std::vector<std::string>& rows, double resolution = 1.0) {
  OccupancyGrid g;
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  g.resolution = resolution;
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, kFree);
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c)
      g.At({c, g.height - 1 - r}) = rows[r][c] == '#' ? kOccupied : kFree;
  }
  return g;
}

CostmapOptions NoInflation() {
  CostmapOptions o;
  o.inscribed_radius_m = 0.0;
  o.inflation_radius_m = 0.0;
  return o;
}

TEST(MovingAi, LoadsMapsAndScenarios) {
  auto grid = LoadMovingAiMap(kData + "/movingai/arena.map");
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(grid->width, 49);
  EXPECT_EQ(grid->height, 49);
  auto problems = LoadMovingAiScenarios(kData + "/movingai/arena.map.scen");
  ASSERT_TRUE(problems.ok()) << problems.error();
  EXPECT_EQ(problems->size(), 160u);
  const std::string bad = holonav::testing::FreshTestDir() + "/bad.map";
  std::ofstream(bad) << "type octile\nheight 3\nwidth 4\nmap\n....\n.X..\n";
  auto error = LoadMovingAiMap(bad);
  ASSERT_FALSE(error.ok());
  EXPECT_NE(error.error().find("unknown terrain 'X'"), std::string::npos) << error.error();
  std::ofstream(bad) << "type octile\nheight 3\nwidth 4\nmap\n....\n....\n";
  EXPECT_NE(LoadMovingAiMap(bad).error().find("truncated: 2 of 3 rows"), std::string::npos);
}

TEST(Costmap, InflationFollowsTheNav2Formula) {
  std::vector<std::string> rows(41, std::string(41, '.'));
  rows[20][20] = '#';
  CostmapOptions o;  // 0.25 inscribed, 0.55 inflation, k = 3
  const Costmap costmap(Grid(rows, 0.05), o);
  EXPECT_EQ(costmap.Cost({20, 20}), kLethalCost);
  for (int dx = 1; dx <= 15; ++dx) {
    for (int dy = 0; dy <= dx; ++dy) {
      const double d = std::hypot(dx, dy) * 0.05;
      std::uint8_t expected = d <= 0.25 ? kInscribedCost
                              : d > 0.55
                                  ? 0
                                  : static_cast<std::uint8_t>(252.0 * std::exp(-3.0 * (d - 0.25)));
      EXPECT_EQ(costmap.Cost({20 + dx, 20 + dy}), expected) << dx << "," << dy;
    }
  }
  EXPECT_EQ(InflationCost(0.30, o), static_cast<std::uint8_t>(252.0 * std::exp(-3.0 * 0.05)));
}

/// The distance (m) from a map point to the nearest lethal cell's square, by brute force.
double DistanceToLethalSquares(const Costmap& costmap, double x, double y) {
  const OccupancyGrid& map = costmap.Map();
  const double c = std::cos(map.origin.z()), s = std::sin(map.origin.z());
  // The point in the grid's own axes (metres from the corner of cell (0, 0)).
  const double u = c * (x - map.origin.x()) + s * (y - map.origin.y());
  const double v = -s * (x - map.origin.x()) + c * (y - map.origin.y());
  double best = std::numeric_limits<double>::infinity();
  for (int cy = 0; cy < map.height; ++cy) {
    for (int cx = 0; cx < map.width; ++cx) {
      if (costmap.Cost({cx, cy}) != kLethalCost) continue;
      const double u0 = cx * map.resolution, v0 = cy * map.resolution;
      const double du = std::max({u0 - u, 0.0, u - (u0 + map.resolution)});
      const double dv = std::max({v0 - v, 0.0, v - (v0 + map.resolution)});
      best = std::min(best, std::hypot(du, dv));
    }
  }
  return best;
}

TEST(Costmap, ClearanceIsALowerBoundOnTheDistanceToTheObstacleSquaresAndTight) {
  // Random walls and posts on a rotated map with coarse cells: at random points the clearance
  // never exceeds the true distance to the obstacle cells' squares (capped at the inflation
  // radius), falls short of it by at most 0.71 of a cell, and is exact at cell corners.
  std::mt19937 rng(11);
  for (const double yaw : {0.0, 0.4}) {
    std::vector<std::string> rows(40, std::string(50, '.'));
    for (int k = 0; k < 40; ++k) rows[rng() % 40][rng() % 50] = '#';
    for (int x = 10; x < 30; ++x) rows[20][x] = '#';
    OccupancyGrid grid = Grid(rows, 0.1);
    grid.origin = {1.5, -2.0, yaw};
    const Costmap costmap(grid, CostmapOptions{});
    const double cap = costmap.Options().inflation_radius_m;
    std::uniform_real_distribution<double> cell_u(0.0, 50.0), cell_v(0.0, 40.0);
    for (int k = 0; k < 3000; ++k) {
      // A point in the grid's axes; every 3rd on a cell corner.
      double u = cell_u(rng), v = cell_v(rng);
      if (k % 3 == 0) {
        u = std::floor(u);
        v = std::floor(v);
      }
      u *= 0.1;
      v *= 0.1;
      const double x = grid.origin.x() + std::cos(yaw) * u - std::sin(yaw) * v;
      const double y = grid.origin.y() + std::sin(yaw) * u + std::cos(yaw) * v;
      if (!grid.CellAt(x, y)) continue;
      const double truth = std::min(cap, DistanceToLethalSquares(costmap, x, y));
      const double clearance = costmap.ClearanceAt(x, y);
      ASSERT_LE(clearance, truth + 1e-5) << u << "," << v << " yaw " << yaw;
      ASSERT_GE(clearance, truth - 0.71 * 0.1 - 1e-5) << u << "," << v << " yaw " << yaw;
      if (k % 3 == 0) {
        ASSERT_NEAR(clearance, truth, 1e-5) << u << "," << v << " yaw " << yaw;
      }
    }
  }
  const Costmap empty(Grid({"...", "..."}, 0.1), CostmapOptions{});
  EXPECT_EQ(empty.ClearanceAt(-0.01, 0.05), 0.0);  // off the map
}

TEST(Costmap, RuntimeObstaclesInflateToo) {
  Costmap costmap(Grid(std::vector<std::string>(40, std::string(40, '.')), 0.1), CostmapOptions{});
  EXPECT_EQ(costmap.CostAt(2.0, 2.0), 0);
  costmap.AddObstacleDisc(2.0, 2.0, 0.2);
  costmap.Reinflate();
  EXPECT_EQ(costmap.CostAt(2.0, 2.0), kLethalCost);
  // Cell centres: the disc's top cell is at y = 2.15; (2.0, 2.3) is 0.2 m from it, (2.0, 2.5) 0.4
  // m.
  EXPECT_EQ(costmap.CostAt(2.0, 2.3), kInscribedCost);
  EXPECT_EQ(costmap.CostAt(2.0, 2.5), InflationCost(0.4, CostmapOptions{}));
  costmap.ClearObstacles();
  costmap.Reinflate();
  EXPECT_EQ(costmap.CostAt(2.0, 2.0), 0);
}

TEST(GridPlanner, OptimalOnSmallGridsWithKnownAnswers) {
  const Costmap open(Grid(std::vector<std::string>(5, ".....")), NoInflation());
  GridPlanner planner(open, {0.0, 1.0, false});
  Plan plan = planner.PlanCells({0, 0}, {4, 4});
  ASSERT_TRUE(plan.found());
  EXPECT_NEAR(plan.raw_length, 4.0 * std::sqrt(2.0), 1e-12);
  plan = planner.PlanCells({0, 0}, {4, 1});
  EXPECT_NEAR(plan.raw_length, 3.0 + std::sqrt(2.0), 1e-12);
  // A wall with one gap: around it.
  const Costmap wall(Grid({".....", "####.", ".....", ".####", "....."}), NoInflation());
  GridPlanner around(wall, {0.0, 1.0, false});
  plan = around.PlanCells({0, 4}, {0, 0});  // bottom-left to top-left, through both gaps
  ASSERT_TRUE(plan.found());
  // Right along the top row to the gap at column 4, down, left along the middle row, down the
  // gap at column 0: no corner cutting rules out every diagonal at the gaps: 4+1+1+4+1+1 = 12.
  EXPECT_NEAR(plan.raw_length, 12.0, 1e-12) << plan.raw_length;
  EXPECT_EQ(GridPlanner(wall, {0.0, 0.0, false}).PlanCells({0, 4}, {0, 0}).raw_length,
            plan.raw_length);  // Dijkstra
}

TEST(GridPlanner, NoPathThroughAOneCellWallOrABlockedDiagonal) {
  const Costmap wall(Grid({"..#..", "..#..", "..#..", "..#..", "..#.."}), NoInflation());
  GridPlanner planner(wall);
  Plan plan = planner.PlanCells({0, 2}, {4, 2});
  EXPECT_EQ(plan.status, PlanStatus::kNoPath);
  EXPECT_FALSE(plan.reason.empty());
  // Two blocked cells touching at a corner: the diagonal between them is not a passage.
  const Costmap diagonal(Grid({"..#..", "..#..", ".#...", ".#...", ".#..."}), NoInflation());
  GridPlanner p2(diagonal);
  EXPECT_EQ(p2.PlanCells({0, 4}, {4, 4}).status, PlanStatus::kNoPath);
}

TEST(Segment, ExactTraversalRefusesBlockedCornersAndCellsItClips) {
  // Text row 0 is the top (grid y = 3): blocked cells at grid (1, 2) and (2, 1), which touch at
  // the corner point (2, 2).
  const Costmap costmap(Grid({"....", ".#..", "..#.", "...."}), NoInflation());
  // From free (1, 1) to free (2, 2) exactly through that corner: the blocked diagonal. Refused.
  EXPECT_FALSE(SegmentTraversable(costmap, {1.5, 1.5}, {2.5, 2.5}));
  // The same diagonal between free cells elsewhere is fine.
  EXPECT_TRUE(SegmentTraversable(costmap, {2.5, 2.5}, {3.5, 3.5}));
  // Into a blocked cell.
  EXPECT_FALSE(SegmentTraversable(costmap, {0.5, 2.5}, {1.5, 2.5}));
  // Clipping the blocked cell (1, 2) by a corner sliver (x in [1.83, 2), y just above 2):
  // refused. Sampling every quarter cell would miss it.
  EXPECT_FALSE(SegmentTraversable(costmap, {0.5, 1.9}, {2.5, 2.05}));
  // Along free cells only.
  EXPECT_TRUE(SegmentTraversable(costmap, {0.5, 3.5}, {3.5, 3.5}));
  EXPECT_TRUE(SegmentTraversable(costmap, {3.5, 0.5}, {3.5, 3.5}));
  EXPECT_TRUE(SegmentTraversable(costmap, {0.2, 0.2}, {3.8, 0.9}));
  // The cost cap: a segment may be refused for crossing costlier cells than allowed.
  EXPECT_TRUE(SegmentTraversable(costmap, {0.5, 3.5}, {3.5, 3.5}, 0));
}

TEST(GridPlanner, ExpectedFailuresAreStatuses) {
  const Costmap costmap(Grid({".....", ".#...", "....."}), NoInflation());
  GridPlanner planner(costmap);
  EXPECT_EQ(planner.PlanCells({1, 1}, {4, 0}).status, PlanStatus::kStartOccupied);
  EXPECT_EQ(planner.PlanCells({0, 0}, {1, 1}).status, PlanStatus::kGoalOccupied);
  EXPECT_EQ(planner.PlanPath({-1.0, 0.5}, {4.5, 0.5}).status, PlanStatus::kStartOutsideMap);
  EXPECT_EQ(planner.PlanPath({0.5, 0.5}, {40.5, 0.5}).status, PlanStatus::kGoalOutsideMap);
  EXPECT_TRUE(planner.PlanPath({0.5, 0.5}, {4.5, 2.5}).found());
}

TEST(GridPlanner, ArenaScenariosAreOptimalAndSmoothingNeverLengthens) {
  auto grid = LoadMovingAiMap(kData + "/movingai/arena.map");
  auto problems = LoadMovingAiScenarios(kData + "/movingai/arena.map.scen");
  ASSERT_TRUE(grid.ok() && problems.ok());
  const Costmap costmap(*grid, NoInflation());
  GridPlanner planner(costmap, {0.0, 1.0, true});
  for (const MovingAiProblem& p : *problems) {
    const Plan plan = planner.PlanCells(MovingAiToCell(*grid, p.start_x, p.start_y),
                                        MovingAiToCell(*grid, p.goal_x, p.goal_y));
    ASSERT_TRUE(plan.found());
    // The scenario files print the optimum to 5-6 significant digits.
    EXPECT_NEAR(plan.raw_length, p.optimal_length, 5e-5 * std::max(1.0, p.optimal_length))
        << p.bucket;
    EXPECT_LE(plan.length, plan.raw_length + 1e-9);
    for (std::size_t i = 1; i < plan.path.size(); ++i)
      EXPECT_TRUE(SegmentTraversable(costmap, plan.path[i - 1], plan.path[i]));
  }
}

/// A random grid: blocked cells with probability `density`, plus a few long walls with gaps, so
/// runs are long, cross 64-cell words, and end at forced neighbours.
OccupancyGrid RandomGrid(std::mt19937_64& rng, int width, int height, double density,
                         int walls = 3) {
  OccupancyGrid g;
  g.width = width;
  g.height = height;
  g.resolution = 1.0;
  g.data.assign(static_cast<std::size_t>(width) * height, kFree);
  std::bernoulli_distribution blocked(density);
  for (auto& v : g.data) v = blocked(rng) ? kOccupied : kFree;
  std::uniform_int_distribution<int> column(0, width - 1), row(0, height - 1);
  for (int k = 0; k < walls; ++k) {
    const int x = column(rng), y = row(rng);
    for (int i = 0; i < width; ++i)
      if (i % 17 != 5) g.At({i, y}) = kOccupied;
    for (int j = 0; j < height; ++j)
      if (j % 13 != 3) g.At({x, j}) = kOccupied;
  }
  return g;
}

CostmapOptions InflatedCells() {  // on a resolution-1 grid: costs up to 2.5 cells out
  CostmapOptions o;
  o.inscribed_radius_m = 0.0;
  o.inflation_radius_m = 2.5;
  o.cost_scaling_factor = 0.8;
  return o;
}

// The runs of jump point search read 64 cells a word; stepping a cell at a time is the
// reference, in all four directions, on widths either side of a word, with costs not counting
// (runs through every traversable cell) and counting (only through open cells: cost 0 and no
// costly neighbour; the first other traversable cell ends the run as a jump point).
TEST(RunBits, WordScansEqualStepByStep) {
  std::mt19937_64 rng(61);
  for (const int width : {1, 2, 63, 64, 65, 130, 200})
    for (const double density : {0.001, 0.08})
      for (const bool costs_count : {false, true}) {
        const Costmap costmap(RandomGrid(rng, width, 70, density, density < 0.01 ? 0 : 3),
                              costs_count ? InflatedCells() : NoInflation());
        RunBits runs;
        runs.Update(costmap, costs_count);
        auto free = [&](int x, int y) { return costmap.Traversable({x, y}); };
        auto costly = [&](int x, int y) { return free(x, y) && costmap.Cost({x, y}) != kFreeCost; };
        auto open = [&](int x, int y) {
          if (!free(x, y)) return false;
          if (!costs_count) return true;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              if (costly(x + dx, y + dy)) return false;
          return true;
        };
        auto reference = [&](int x, int y, int dx, int dy, int gx, int gy) {
          for (int n = 1;; ++n) {
            x += dx;
            y += dy;
            if (!free(x, y)) return 0;
            if ((x == gx && y == gy) || !open(x, y)) return n;
            const bool forced = dx != 0 ? (free(x, y - 1) && !free(x - dx, y - 1)) ||
                                              (free(x, y + 1) && !free(x - dx, y + 1))
                                        : (free(x - 1, y) && !free(x - 1, y - dy)) ||
                                              (free(x + 1, y) && !free(x + 1, y - dy));
            if (forced) return n;
          }
        };
        std::uniform_int_distribution<int> column(0, width - 1), row(0, 69);
        const int kDirections[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        int long_runs = 0, ended_by_costs = 0;
        for (int k = 0; k < 3000; ++k) {
          const int x = column(rng), y = row(rng);
          ASSERT_EQ(runs.Open(x, y), open(x, y)) << "(" << x << ", " << y << ")";
          // Half the goals on the run's line, so reaching the goal is tested too.
          const int gx = k % 2 ? column(rng) : x, gy = k % 4 == 1 ? y : row(rng);
          for (const auto& d : kDirections) {
            const int expected = reference(x, y, d[0], d[1], gx, gy);
            ASSERT_EQ(runs.Run(x, y, d[0], d[1], gx, gy), expected)
                << "width " << width << (costs_count ? ", costs count" : "") << " from (" << x
                << ", " << y << ") towards (" << d[0] << ", " << d[1] << "), goal (" << gx << ", "
                << gy << ")";
            long_runs += expected > 64;
            ended_by_costs += expected > 0 && !open(x + expected * d[0], y + expected * d[1]);
          }
        }
        if (width >= 130 && density < 0.01) {
          EXPECT_GT(long_runs, 0) << "no run crossed a whole word";
        }
        if (costs_count && width >= 63) {
          EXPECT_GT(ended_by_costs, 0) << "no run ended at a costly cell's neighbour";
        }
      }
}

// Jump point search and the landmarks keep A*'s optimum: on random grids (some of them in
// several unconnected parts), with and without inflation costs (where they count, runs pass
// only through cost-0 space and the rest is expanded cell by cell, and the landmarks bound the
// heuristic), all find a path or none, of the same cost (and length where costs do not count),
// and the smoothed path stays in free cells and is never longer.
TEST(GridPlanner, JumpPointsFindTheSameOptimumAsAStarOnRandomGrids) {
  std::mt19937_64 rng(62);
  const CostmapOptions inflated = InflatedCells();
  for (const double cost_weight : {0.0, 3.0}) {
    int solved = 0, fewer_expanded = 0, more_expanded = 0, trials = 0;
    for (int map = 0; map < 12; ++map) {
      const int width = 20 + 23 * map, height = 30 + 11 * map;
      const Costmap costmap(RandomGrid(rng, width, height, 0.01 + 0.02 * map),
                            map % 2 ? inflated : NoInflation());
      GridPlanner jump(costmap, {cost_weight, 1.0, true, true});  // and landmarks, with costs
      GridPlanner a_star(costmap, {cost_weight, 1.0, true, false, 0});
      GridPlanner a_star_landmarks(costmap, {cost_weight, 1.0, true, false, 4});
      std::uniform_int_distribution<int> column(0, width - 1), row(0, height - 1);
      for (int k = 0; k < 60; ++k) {
        const Cell start{column(rng), row(rng)}, goal{column(rng), row(rng)};
        if (!costmap.Traversable(start) || !costmap.Traversable(goal)) continue;
        ++trials;
        const Plan expected = a_star.PlanCells(start, goal);
        const Plan plan = jump.PlanCells(start, goal);
        ASSERT_EQ(plan.status, expected.status)
            << "cost weight " << cost_weight << " map " << map << " trial " << k;
        if (!plan.found()) continue;
        ++solved;
        // Equal cost (what both minimise) to the fixed point's rounding; with costs, several
        // paths of that cost may differ in length, so the length is compared without them.
        ASSERT_NEAR(jump.LastCost(), a_star.LastCost(), 1e-6)
            << "cost weight " << cost_weight << " map " << map << " trial " << k;
        ASSERT_TRUE(a_star_landmarks.PlanCells(start, goal).found());
        ASSERT_NEAR(a_star_landmarks.LastCost(), a_star.LastCost(), 1e-6)
            << "landmarks, cost weight " << cost_weight << " map " << map << " trial " << k;
        if (cost_weight == 0.0) {
          ASSERT_NEAR(plan.raw_length, expected.raw_length, 1e-9);
        }
        EXPECT_LE(plan.length, plan.raw_length + 1e-9);
        for (std::size_t i = 1; i < plan.path.size(); ++i)
          ASSERT_TRUE(SegmentTraversable(costmap, plan.path[i - 1], plan.path[i]));
        fewer_expanded += jump.Expanded() < a_star.Expanded();
        more_expanded += jump.Expanded() > a_star.Expanded();
      }
    }
    EXPECT_GT(solved, 200);
    EXPECT_GT(solved, trials / 2);
    // The point of it. Where costs count, the inflated maps here are mostly costly cells,
    // which both expand alike.
    EXPECT_GT(fewer_expanded, solved * (cost_weight == 0.0 ? 8 : 5) / 10)
        << "cost weight " << cost_weight;
    EXPECT_LT(more_expanded, solved / 20) << "cost weight " << cost_weight;
  }
}

// The landmarks see detours: on willow (rooms off corridors), cost-aware A* with them expands
// fewer cells than with the octile distance alone, for the same optimal cost.
TEST(GridPlanner, LandmarksExpandFewerCellsOnWillowForTheSameCost) {
  auto grid = LoadMapServerMap(kData + "/maps/willow-2010-02-18-0.10.yaml");
  ASSERT_TRUE(grid.ok()) << grid.error();
  const Costmap costmap(*grid, CostmapOptions{});
  GridPlanner octile(costmap, {3.0, 1.0, true, false, 0});
  GridPlanner landmarks(costmap, {3.0, 1.0, true, false, 4});
  std::vector<Cell> free_cells;
  for (int y = 0; y < grid->height; ++y)
    for (int x = 0; x < grid->width; ++x)
      if (costmap.Traversable({x, y})) free_cells.push_back({x, y});
  std::mt19937_64 rng(63);
  std::uniform_int_distribution<std::size_t> pick(0, free_cells.size() - 1);
  int solved = 0, fewer = 0;
  std::size_t expanded_octile = 0, expanded_landmarks = 0;
  for (int k = 0; k < 40; ++k) {
    const Cell start = free_cells[pick(rng)], goal = free_cells[pick(rng)];
    const Plan a = octile.PlanCells(start, goal);
    const Plan b = landmarks.PlanCells(start, goal);
    ASSERT_EQ(a.status, b.status);
    if (!a.found()) continue;
    ++solved;
    EXPECT_NEAR(landmarks.LastCost(), octile.LastCost(), 1e-6);
    fewer += landmarks.Expanded() < octile.Expanded();
    expanded_octile += octile.Expanded();
    expanded_landmarks += landmarks.Expanded();
  }
  EXPECT_GT(solved, 30);
  EXPECT_GT(fewer, solved * 8 / 10);
  EXPECT_LT(expanded_landmarks * 2, expanded_octile) << "not even half as many";
}

// The runs are rebuilt when the costmap changes: the same planner goes around an obstacle
// added at run time, as a fresh A* does.
TEST(GridPlanner, JumpPointsSeeObstaclesAddedAtRunTime) {
  Costmap costmap(Grid(std::vector<std::string>(30, std::string(90, '.'))), NoInflation());
  GridPlanner jump(costmap, {0.0, 1.0, true, true});
  const Plan straight = jump.PlanCells({2, 15}, {87, 15});
  ASSERT_TRUE(straight.found());
  EXPECT_NEAR(straight.raw_length, 85.0, 1e-12);
  costmap.AddObstacleDisc(45.0, 15.0, 6.0);
  costmap.Reinflate();
  const Plan around = jump.PlanCells({2, 15}, {87, 15});
  ASSERT_TRUE(around.found());
  EXPECT_GT(around.raw_length, 85.5);
  EXPECT_NEAR(around.raw_length,
              GridPlanner(costmap, {0.0, 1.0, true, false}).PlanCells({2, 15}, {87, 15}).raw_length,
              1e-9);
  for (std::size_t i = 1; i < around.path.size(); ++i)
    EXPECT_TRUE(SegmentTraversable(costmap, around.path[i - 1], around.path[i]));
  // A costmap assigned over this one (a map reloaded in place) is seen as a change too.
  // (Built and re-inflated once, as this one was: a per-costmap count would match.)
  Costmap reloaded(Grid(std::vector<std::string>(30, std::string(90, '.'))), NoInflation());
  reloaded.Reinflate();
  costmap = reloaded;
  EXPECT_NEAR(jump.PlanCells({2, 15}, {87, 15}).raw_length, 85.0, 1e-12);
}

// On its own thread the planner finds what it finds on the caller's: the same paths on willow,
// whether taken at once or after the caller has done other reads of the costmap meanwhile.
TEST(BackgroundPlanner, FindsTheSamePlansAsTheGridPlannerOnItsOwnThread) {
  auto grid = LoadMapServerMap(kData + "/maps/willow-2010-02-18-0.10.yaml");
  ASSERT_TRUE(grid.ok()) << grid.error();
  const Costmap costmap(*grid, CostmapOptions{});
  GridPlanner here(costmap);
  BackgroundPlanner background(costmap);
  EXPECT_FALSE(background.Pending());
  EXPECT_FALSE(background.Take().has_value()) << "nothing was asked for";
  std::vector<Eigen::Vector2d> free_points;
  for (int y = 0; y < grid->height; y += 7)
    for (int x = 0; x < grid->width; x += 7)
      if (costmap.Traversable({x, y})) free_points.push_back(grid->CellCenter({x, y}));
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<std::size_t> pick(0, free_points.size() - 1);
  int found = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector2d start = free_points[pick(rng)], goal = free_points[pick(rng)];
    background.Request(start, goal);
    EXPECT_TRUE(background.Pending());
    volatile double reads = 0.0;  // the caller reads the costmap while the search runs
    for (int i = 0; i < 1000; ++i) reads = reads + costmap.ClearanceAt(start.x(), start.y());
    const auto taken = background.Take();
    ASSERT_TRUE(taken.has_value());
    EXPECT_FALSE(background.Pending());
    const Plan expected = here.PlanPath(start, goal);
    ASSERT_EQ(taken->status, expected.status) << taken->reason;
    found += expected.found();
    EXPECT_EQ(taken->path, expected.path);
    EXPECT_EQ(taken->length, expected.length);
  }
  EXPECT_GT(found, 10);
}

// A request made while another is pending replaces it; Finish lets the costmap be written, and
// the plan taken after is the one of the costmap it was asked on; a pending request does not
// hold up the destructor.
TEST(BackgroundPlanner, TheLastRequestIsTakenAndFinishLetsTheCostmapBeWritten) {
  Costmap costmap(Grid(std::vector<std::string>(30, std::string(90, '.'))), NoInflation());
  BackgroundPlanner planner(costmap, {0.0, 1.0, true, true});
  planner.Request({2.5, 15.5}, {40.5, 15.5});
  planner.Request({2.5, 15.5}, {87.5, 15.5});  // replaces the first
  planner.Finish();
  costmap.AddObstacleDisc(45.0, 15.0, 6.0);  // written after Finish: not seen by that search
  costmap.Reinflate();
  const auto straight = planner.Take();
  ASSERT_TRUE(straight.has_value());
  ASSERT_TRUE(straight->found()) << straight->reason;
  EXPECT_NEAR(straight->length, 85.0, 1e-9) << "the second request, on the costmap before";
  EXPECT_FALSE(planner.Take().has_value()) << "taken once";
  planner.Request({2.5, 15.5}, {87.5, 15.5});
  const auto around = planner.Take();
  ASSERT_TRUE(around.has_value());
  ASSERT_TRUE(around->found());
  EXPECT_GT(around->length, 85.5) << "the disc is seen by the next search";
  // Blocked start: the status, as on the caller's thread.
  planner.Request({45.5, 15.5}, {87.5, 15.5});
  EXPECT_EQ(planner.Take()->status, PlanStatus::kStartOccupied);
  // PlanNow drops what is pending and plans here.
  planner.Request({2.5, 2.5}, {87.5, 2.5});
  EXPECT_NEAR(planner.PlanNow({2.5, 28.5}, {87.5, 28.5}).length, 85.0, 1e-9);
  EXPECT_FALSE(planner.Pending());
  for (int k = 0; k < 20; ++k) {  // destroyed with a search pending or running
    BackgroundPlanner short_lived(costmap, {0.0, 1.0, true, true});
    short_lived.Request({2.5, 15.5}, {87.5, 15.5});
  }
}

TEST(OmplPlanner, EveryPlannerFindsAValidPath) {
  auto grid = LoadMapServerMap(kData + "/maps/tb3_sandbox.yaml");
  ASSERT_TRUE(grid.ok()) << grid.error();
  CostmapOptions o;
  o.inscribed_radius_m = 0.1;
  o.inflation_radius_m = 0.3;
  const Costmap costmap(*grid, o);
  GridPlanner grid_planner(costmap);
  const Eigen::Vector2d start(-1.5, -0.5), goal(1.5, 0.5);
  const Plan reference = grid_planner.PlanPath(start, goal);
  ASSERT_TRUE(reference.found()) << reference.reason;
  for (auto type :
       {OmplPlannerType::kRRTConnect, OmplPlannerType::kRRTStar, OmplPlannerType::kInformedRRTStar,
        OmplPlannerType::kPRMStar, OmplPlannerType::kBITStar}) {
    OmplPlanOptions options;
    options.time_limit_s = 0.5;
    options.length_threshold_m = 1.2 * reference.length;
    const Plan plan = PlanWithOmpl(costmap, type, start, goal, options);
    ASSERT_TRUE(plan.found()) << OmplPlannerName(type) << ": " << plan.reason;
    EXPECT_LE(plan.length, plan.raw_length + 1e-9);
    for (std::size_t i = 1; i < plan.path.size(); ++i) {
      EXPECT_TRUE(SegmentTraversable(costmap, plan.path[i - 1], plan.path[i]))
          << OmplPlannerName(type);
    }
  }
  EXPECT_EQ(PlanWithOmpl(costmap, OmplPlannerType::kRRTConnect, {-100, 0}, goal).status,
            PlanStatus::kStartOutsideMap);
  EXPECT_EQ(OmplPlannerFromName("ompl-bitstar"), OmplPlannerType::kBITStar);
  EXPECT_FALSE(OmplPlannerFromName("ompl-astar").has_value());
}

/// The distance (m) from the robot's centre to the nearest map obstacle cell's square within
/// 1 m (infinity when none), searched cell by cell; the map's origin has no yaw.
double NearbyWallDistance(const Costmap& costmap, const Eigen::Vector3d& pose) {
  const OccupancyGrid& map = costmap.Map();
  const double r = map.resolution;
  const int cx = static_cast<int>(std::floor((pose.x() - map.origin.x()) / r));
  const int cy = static_cast<int>(std::floor((pose.y() - map.origin.y()) / r));
  const int n = static_cast<int>(std::ceil(1.0 / r));
  double best = std::numeric_limits<double>::infinity();
  for (int y = cy - n; y <= cy + n; ++y) {
    for (int x = cx - n; x <= cx + n; ++x) {
      if (!costmap.Contains({x, y}) || costmap.Cost({x, y}) != kLethalCost) continue;
      const double x0 = map.origin.x() + x * r, y0 = map.origin.y() + y * r;
      const double dx = std::max({x0 - pose.x(), 0.0, pose.x() - (x0 + r)});
      const double dy = std::max({y0 - pose.y(), 0.0, pose.y() - (y0 + r)});
      best = std::min(best, std::hypot(dx, dy));
    }
  }
  return best;
}

/// Drives the simulated Pepper with DWA on `costmap` (true pose as localization), replanning
/// when blocked. Returns the final pose.
struct DriveResult {
  bool reached = false;
  int collisions = 0;
  double min_clearance_m = std::numeric_limits<double>::infinity();  ///< true, to wall squares
  Eigen::Vector3d pose;
  double seconds = 0.0;
};

DriveResult Drive(const Costmap& costmap, const Eigen::Vector3d& start, const Eigen::Vector2d& goal,
                  double goal_yaw) {
  sim::SimPepperOptions options;
  options.initial_map_pose = start;
  options.is_occupied = [&costmap](double x, double y) {
    return costmap.Map().IsOccupiedAt(x, y, 65) || costmap.CostAt(x, y) == kLethalCost;
  };
  sim::SimMemory memory;
  sim::SimPepper pepper(options, memory);
  pepper.wakeUp();
  GridPlanner planner(costmap);
  DwaController dwa(costmap);
  auto pose_now = [&] { return geometry::ToPlanar(pepper.TrueMapTFoot()); };
  Plan plan = planner.PlanPath(start.head<2>(), goal);
  EXPECT_TRUE(plan.found()) << plan.reason;
  dwa.SetPath(plan.path, goal_yaw);
  DriveResult result;
  for (int cycle = 0; cycle < 1500; ++cycle) {
    const auto v = pepper.getRobotVelocity();
    const DwaCommand command = dwa.Compute(pose_now(), {v[0], v[1], v[2]}, true);
    if (command.status == DwaCommand::Status::kGoalReached) {
      result.reached = true;
      break;
    }
    if (command.status == DwaCommand::Status::kBlocked) {
      plan = planner.PlanPath(pose_now().head<2>(), goal);
      if (plan.found()) dwa.SetPath(plan.path, goal_yaw);
    }
    pepper.move(command.vx, command.vy, command.wz);
    pepper.Advance(0.1);
    const Eigen::Vector3d p = pose_now();
    result.min_clearance_m = std::min(result.min_clearance_m, NearbyWallDistance(costmap, p));
  }
  pepper.stopMove();
  pepper.Advance(1.0);
  result.collisions = pepper.CollisionCount();
  result.pose = pose_now();
  result.seconds = pepper.Now();
  return result;
}

/// The service's costmap: Pepper's 0.25 m base plus 0.10 m of padding for the planner.
CostmapOptions PepperCostmap() {
  CostmapOptions o;
  o.inscribed_radius_m = 0.35;
  return o;
}

// DWA keeps the base robot_radius_m + clearance_m (0.28 m) from the walls' cells, less what
// the base's acceleration limits make it stray from a roll-out within a cycle (1 cm allowed).
// Checked against inscribed cells instead (distances between cell centres), the base came
// within 0.2 m of willow's walls here and touched them.
constexpr double kMinWallClearanceM = 0.25 + 0.03 - 0.01;

TEST(Dwa, DrivesPepperFromACorridorIntoAWillowRoom) {
  auto grid = LoadMapServerMap(kData + "/maps/willow-2010-02-18-0.10.yaml");
  ASSERT_TRUE(grid.ok());
  const Costmap costmap(*grid, PepperCostmap());
  const Eigen::Vector2d goal(25.0, 18.0);
  const DriveResult r = Drive(costmap, {33.0, 29.0, -2.0}, goal, M_PI / 2);
  EXPECT_TRUE(r.reached);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.min_clearance_m, kMinWallClearanceM);
  EXPECT_LT((r.pose.head<2>() - goal).norm(), 0.10 + 0.02);  // 0.10 m, plus braking after "reached"
  EXPECT_LT(std::abs(geometry::WrapAngle(r.pose.z() - M_PI / 2)), 0.1 + 0.02);
}

// The willow leg that used to stall (session 1's note): from the room at the corridor's end,
// through its door and a second doorway, into the west wing.
TEST(Dwa, ThreadsTwoDoorwaysFromTheRoomIntoTheWestWing) {
  auto grid = LoadMapServerMap(kData + "/maps/willow-2010-02-18-0.10.yaml");
  ASSERT_TRUE(grid.ok());
  const Costmap costmap(*grid, CostmapOptions{});
  const Eigen::Vector2d goal(12.0, 30.0);
  const DriveResult r = Drive(costmap, {25.0, 18.0, M_PI / 2}, goal, M_PI);
  EXPECT_TRUE(r.reached) << "ended at " << r.pose.transpose() << " after " << r.seconds << " s";
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.min_clearance_m, kMinWallClearanceM);
  EXPECT_LT((r.pose.head<2>() - goal).norm(), 0.10 + 0.02);
}

TEST(Dwa, EveryStepKeepsTheFootprintAndClearanceFromTheObstacleSquares) {
  // A post of one 0.10 m cell; the robot beside it at random (where the costmap sees it clear),
  // moving, its path straight on past it. The next step of every command DWA gives keeps the
  // robot's centre robot_radius_m + clearance_m (0.28 m) from the post's square, by brute force.
  // Checked against the costmap's inscribed cells instead (0.35 m between cell centres), one step
  // came nearer (0.278 m).
  std::vector<std::string> rows(40, std::string(40, '.'));
  rows[19][20] = '#';  // cell (20, 20): the square [2.0, 2.1] x [2.0, 2.1]
  const Costmap costmap(Grid(rows, 0.1), PepperCostmap());
  const DwaOptions options;
  const double required = options.robot_radius_m + options.clearance_m;
  auto post_distance = [](const Eigen::Vector2d& p) {
    const double dx = std::max({2.0 - p.x(), 0.0, p.x() - 2.1});
    const double dy = std::max({2.0 - p.y(), 0.0, p.y() - 2.1});
    return std::hypot(dx, dy);
  };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int moving = 0, near = 0;
  double closest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 800; ++k) {
    const double bearing = 2.0 * M_PI * unit(rng);
    const Eigen::Vector2d robot =
        Eigen::Vector2d(2.05, 2.05) +
        (0.31 + 0.1 * unit(rng)) * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    if (costmap.ClearanceAt(robot.x(), robot.y()) < required) continue;  // starts clear
    // Heading past the post: off the bearing to it by 60-120 deg either way.
    const double side = unit(rng) < 0.5 ? 1.0 : -1.0;
    const double yaw = bearing + M_PI + side * (M_PI / 3.0 + M_PI / 3.0 * unit(rng));
    const Eigen::Vector2d ahead(std::cos(yaw), std::sin(yaw));
    DwaController dwa(costmap, options);
    dwa.SetPath({robot, robot + 2.0 * ahead}, yaw);
    const DwaCommand c = dwa.Compute({robot.x(), robot.y(), yaw}, {0.25, 0.0, 0.0}, true);
    if (c.status != DwaCommand::Status::kMoving) continue;
    ++moving;
    // The step as DWA rolls it out: one sim_step_s at the mid-step heading.
    const double t = options.sim_step_s, mid = yaw + 0.5 * c.wz * t;
    const Eigen::Vector2d next =
        robot + t * Eigen::Vector2d(std::cos(mid) * c.vx - std::sin(mid) * c.vy,
                                    std::sin(mid) * c.vx + std::cos(mid) * c.vy);
    closest = std::min(closest, post_distance(next));
    if (post_distance(next) < required + 0.02) ++near;
    EXPECT_GE(post_distance(next), required - 1e-6)
        << "from " << robot.transpose() << " yaw " << yaw << ": " << c.vx << " " << c.vy << " "
        << c.wz;
  }
  EXPECT_GT(moving, 300);
  EXPECT_GT(near, 10) << "the test must pass near the post; closest " << closest;
}

TEST(Dwa, KeepsOffAWallTheSensorsSeeWhereTheMapHasNone) {
  // A room the map has empty; in the world a wall (a shelf, or the map's wall where a pose 10
  // cm off puts it) runs along y = 0.65 m, 0.2 m from the path's 4 m at y = 0.85 m. Given
  // what a laser sees of it every cycle, DWA keeps the base off it and reaches the goal;
  // without, it drives into it along the path.
  std::vector<std::string> rows(30, std::string(70, '.'));
  for (int c = 0; c < 70; ++c) rows[0][c] = rows[29][c] = '#';
  for (int r = 0; r < 30; ++r) rows[r][0] = rows[r][69] = '#';
  const Costmap costmap(Grid(rows, 0.1), PepperCostmap());
  auto run = [&](bool sensed) {
    sim::SimPepperOptions options;
    options.initial_map_pose = {0.6, 1.1, 0.0};
    options.is_occupied = [&](double x, double y) {
      return costmap.Map().IsOccupiedAt(x, y, 65) || (y >= 0.55 && y <= 0.65 && x > 1.0);
    };
    sim::SimMemory memory;
    sim::SimPepper pepper(options, memory);
    pepper.wakeUp();
    DwaController dwa(costmap);
    dwa.SetPath({{0.6, 1.1}, {1.2, 0.85}, {5.0, 0.85}, {6.0, 1.1}}, 0.0);
    DriveResult result;
    for (int cycle = 0; cycle < 400; ++cycle) {
      const Eigen::Vector3d p = geometry::ToPlanar(pepper.TrueMapTFoot());
      if (sensed) {  // the wall's face every 2 cm within 3 m, as the side laser returns it
        std::vector<Eigen::Vector2d> points;
        for (double x = 1.0; x <= 7.0; x += 0.02) {
          if (std::abs(x - p.x()) < 3.0) points.emplace_back(x, 0.65);
        }
        dwa.SetSensedPoints(points);
      }
      const auto v = pepper.getRobotVelocity();
      const DwaCommand command = dwa.Compute(p, {v[0], v[1], v[2]}, true);
      if (command.status == DwaCommand::Status::kGoalReached) {
        result.reached = true;
        break;
      }
      pepper.move(command.vx, command.vy, command.wz);
      pepper.Advance(0.1);
      const Eigen::Vector3d q = geometry::ToPlanar(pepper.TrueMapTFoot());
      if (q.x() > 1.0) result.min_clearance_m = std::min(result.min_clearance_m, q.y() - 0.65);
    }
    result.collisions = pepper.CollisionCount();
    return result;
  };
  const DriveResult with = run(true);
  EXPECT_TRUE(with.reached);
  EXPECT_EQ(with.collisions, 0);
  EXPECT_GE(with.min_clearance_m, kMinWallClearanceM);
  const DriveResult without = run(false);
  EXPECT_GT(without.collisions, 0);  // the test's wall is where the path would hit it
}

TEST(Dwa, StopsAtOnceWhenLocalizationIsLost) {
  const Costmap costmap(Grid(std::vector<std::string>(50, std::string(50, '.')), 0.1),
                        CostmapOptions{});
  DwaController dwa(costmap);
  dwa.SetPath({{1.0, 1.0}, {4.0, 1.0}}, 0.0);
  const DwaCommand moving = dwa.Compute({1.0, 1.0, 0.0}, {0.2, 0.0, 0.0}, true);
  EXPECT_EQ(moving.status, DwaCommand::Status::kMoving);
  EXPECT_GT(moving.vx, 0.1);
  const DwaCommand stopped = dwa.Compute({1.0, 1.0, 0.0}, {0.2, 0.0, 0.0}, false);
  EXPECT_EQ(stopped.status, DwaCommand::Status::kStopped);
  EXPECT_EQ(stopped.vx, 0.0);
  EXPECT_EQ(stopped.wz, 0.0);
}

TEST(Dwa, ReportsBlockedWhenEveryMotionCollides) {
  std::vector<std::string> rows(30, std::string(30, '.'));
  for (int r = 0; r < 30; ++r) rows[r][17] = '#';  // a wall 0.2 m ahead
  const Costmap costmap(Grid(rows, 0.1), CostmapOptions{});
  DwaController dwa(costmap);
  dwa.SetPath({{1.3, 1.5}, {2.5, 1.5}}, 0.0);
  const DwaCommand c = dwa.Compute({1.3, 1.5, 0.0}, {0.35, 0.0, 0.0}, true);  // too fast to stop
  EXPECT_EQ(c.status, DwaCommand::Status::kBlocked) << c.reason;
}

}  // namespace
}  // namespace holonav::nav
