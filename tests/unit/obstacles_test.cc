// Obstacles the floor map does not have: the live costmap layer (windowed re-inflation,
// ray-traced clearing, decay), the planner on it (landmarks stay admissible, jump points stay
// exact), Pepper's base sensors through ALMemory (keys, frames, the simulated lasers), and the
// navigator waiting for a person in a doorway or ending "blocked" at a box.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "costmap/costmap.h"
#include "costmap/obstacle_layer.h"
#include "costmap/obstacle_tracks.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "planning/grid_planner.h"
#include "sdk/base_sensors.h"
#include "sdk/sim/sim_base_sensors.h"
#include "sdk/sim/sim_memory.h"
#include "sdk/sim/sim_pepper.h"
#include "sdk/sim/site_obstacles.h"
#include "service/navigator.h"

namespace holonav {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

/// An empty room of w x h cells with a wall all round, at `resolution`.
nav::OccupancyGrid Room(int w, int h, double resolution) {
  nav::OccupancyGrid g;
  g.width = w;
  g.height = h;
  g.resolution = resolution;
  g.data.assign(static_cast<std::size_t>(w) * h, nav::kFree);
  for (int x = 0; x < w; ++x) g.At({x, 0}) = g.At({x, h - 1}) = nav::kOccupied;
  for (int y = 0; y < h; ++y) g.At({0, y}) = g.At({w - 1, y}) = nav::kOccupied;
  return g;
}

/// Two rooms side by side joined by a doorway `door_cells` wide in the wall at x = w / 2.
nav::OccupancyGrid TwoRooms(int w, int h, double resolution, int door_cells) {
  nav::OccupancyGrid g = Room(w, h, resolution);
  for (int y = 0; y < h; ++y) {
    const bool door = y >= h / 2 - door_cells / 2 && y < h / 2 - door_cells / 2 + door_cells;
    if (!door) g.At({w / 2, y}) = nav::kOccupied;
  }
  return g;
}

/// One person walking between `waypoints` at `speed_mps`, pausing `pause_s` at each end.
sim::SiteObstaclesOptions OneWalker(std::vector<Vector2d> waypoints, double speed_mps,
                                    double pause_s) {
  sim::SiteObstaclesOptions options;
  sim::Walker w;
  w.waypoints = std::move(waypoints);
  w.speed_mps = speed_mps;
  w.pause_s = pause_s;
  options.walkers.push_back(w);
  return options;
}

/// `live` after its windowed updates against a full re-inflation of the same layers: the same
/// costs, the same distances up to the inflation radius, and the same clearance at every point
/// of the half-cell lattice (corners, edge midpoints, centres).
void ExpectAsReinflated(const nav::Costmap& live, const std::string& when) {
  const nav::OccupancyGrid& map = live.Map();
  nav::Costmap full = live;
  full.Reinflate();
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      ASSERT_EQ(live.Cost({x, y}), full.Cost({x, y})) << x << "," << y << " " << when;
      if (full.ObstacleDistance({x, y}) <= live.Options().inflation_radius_m) {
        ASSERT_NEAR(live.ObstacleDistance({x, y}), full.ObstacleDistance({x, y}), 1e-6);
      }
    }
  }
  for (int j = 0; j <= 2 * map.height; ++j) {
    for (int i = 0; i <= 2 * map.width; ++i) {
      const double x = std::min(i, 2 * map.width - 1) * 0.5 * map.resolution;
      const double y = std::min(j, 2 * map.height - 1) * 0.5 * map.resolution;
      ASSERT_NEAR(live.ClearanceAt(x, y), full.ClearanceAt(x, y), 1e-6)
          << i << "," << j << " " << when;
    }
  }
}

TEST(LiveCostmap, TheWindowedUpdateEqualsAFullReinflation) {
  nav::OccupancyGrid map = Room(160, 120, 0.05);
  std::mt19937 rng(3);
  for (int k = 0; k < 200; ++k) map.At({10 + int(rng() % 140), 10 + int(rng() % 100)}) = 100;
  nav::Costmap live(map, {});
  const std::uint64_t static_revision = live.StaticRevision();
  std::vector<nav::Cell> marked;
  for (int round = 0; round < 20; ++round) {
    // A few cells on, a few of the earlier ones off, as a laser frame does.
    for (int k = 0; k < 8; ++k) {
      const nav::Cell c{5 + int(rng() % 150), 5 + int(rng() % 110)};
      live.SetLive(c, true);
      marked.push_back(c);
    }
    for (int k = 0; k < 3 && !marked.empty(); ++k) {
      const std::size_t i = rng() % marked.size();
      live.SetLive(marked[i], false);
      marked.erase(marked.begin() + static_cast<std::ptrdiff_t>(i));
    }
    ASSERT_GT(live.UpdateLive(), 0u);
    ExpectAsReinflated(live, "round " + std::to_string(round));
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_EQ(live.StaticRevision(), static_revision);  // the static costs never changed
  EXPECT_EQ(live.UpdateLive(), 0u);                   // nothing new: nothing re-costed
}

// The same in an empty hall, where the window round a change has rows and columns with no
// obstacle at all (and none once the one live cell is cleared again), and at the map's edge.
TEST(LiveCostmap, TheWindowedUpdateEqualsAFullReinflationWhereTheWindowIsEmpty) {
  const nav::OccupancyGrid map = Room(200, 160, 0.05);
  nav::Costmap live(map, {});
  // One cell on and off again (then the window round it has no obstacle at all), on again
  // beside it with a second, and cells at the map's edge.
  const std::vector<std::pair<nav::Cell, bool>> changes = {
      {{100, 80}, true},  {{100, 80}, false}, {{101, 80}, true}, {{103, 84}, true},
      {{101, 80}, false}, {{1, 1}, true},     {{198, 80}, true}};
  for (std::size_t k = 0; k < changes.size(); ++k) {
    live.SetLive(changes[k].first, changes[k].second);
    ASSERT_GT(live.UpdateLive(), 0u);
    ExpectAsReinflated(live, "change " + std::to_string(k));
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(LiveCostmap, ClearanceBelowAnswersAsClearanceAtDoes) {
  // DWA's shortcut: the same answer as ClearanceAt(x, y) < floor at every point and floor,
  // floors near the clearance itself included (where the shortcut must fall back).
  nav::OccupancyGrid map = Room(120, 90, 0.05);
  std::mt19937 rng(11);
  for (int k = 0; k < 150; ++k) map.At({5 + int(rng() % 110), 5 + int(rng() % 80)}) = 100;
  nav::Costmap costmap(map, {});
  std::uniform_real_distribution<double> ux(-0.1, 6.1), uy(-0.1, 4.6), jitter(-0.04, 0.04);
  int near_floor = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = ux(rng), y = uy(rng);
    const double clearance = costmap.ClearanceAt(x, y);
    for (const double floor : {0.0, 0.28, clearance, clearance + jitter(rng)}) {
      ASSERT_EQ(costmap.ClearanceBelow(x, y, floor), clearance < floor)
          << x << "," << y << " floor " << floor << " clearance " << clearance;
    }
    near_floor += std::abs(clearance - 0.28) < 0.02 ? 1 : 0;
  }
  EXPECT_GT(near_floor, 1000);  // the fallback was exercised at DWA's own floor
}

TEST(LiveCostmap, PlansOnItStayOptimalAsObstaclesComeAndGo) {
  // Landmarks built on the static layer bound the cost with live obstacles from below: A* with
  // them (and with jump points updated in place) finds the cost Dijkstra finds, as obstacles are
  // added and removed.
  nav::OccupancyGrid map = TwoRooms(200, 120, 0.05, 30);
  nav::Costmap costmap(map, {});
  nav::GridPlanner fast(costmap);  // jump points + 4 landmarks
  nav::GridPlannerOptions plain;
  plain.heuristic_weight = 0.0;
  plain.jump_points = false;
  plain.landmarks = 0;
  nav::GridPlanner dijkstra(costmap, plain);
  std::mt19937 rng(7);
  std::vector<nav::Cell> marked;
  for (int round = 0; round < 12; ++round) {
    for (int k = 0; k < 30; ++k) {
      const nav::Cell c{5 + int(rng() % 190), 5 + int(rng() % 110)};
      costmap.SetLive(c, round % 3 != 2);  // every third round clears instead
      marked.push_back(c);
    }
    costmap.UpdateLive();
    for (int q = 0; q < 5; ++q) {
      const nav::Cell a{5 + int(rng() % 90), 5 + int(rng() % 110)};
      const nav::Cell b{105 + int(rng() % 90), 5 + int(rng() % 110)};
      const nav::Plan p = fast.PlanCells(a, b);
      const nav::Plan d = dijkstra.PlanCells(a, b);
      ASSERT_EQ(p.found(), d.found()) << p.reason << " / " << d.reason;
      if (p.found()) {
        ASSERT_NEAR(fast.LastCost(), dijkstra.LastCost(), 1e-6 * dijkstra.LastCost());
      }
    }
  }
}

TEST(ObstacleLayer, ARayClearsWhatItPassesAndMarksWhatItHits) {
  const nav::OccupancyGrid map = Room(100, 100, 0.05);
  nav::Costmap costmap(map, {});
  nav::ObstacleLayerOptions options;
  options.mark_padding_m = 0.0;
  nav::ObstacleLayer layer(costmap, options);
  const Vector2d robot(1.0, 2.5);
  // A person at 2 m east: the ray ends on them.
  layer.AddRays({{robot, Vector2d(3.0, 2.5), true}}, 0.0);
  layer.Apply(0.0);
  const nav::Cell at = *map.CellAt(3.0, 2.5);
  EXPECT_TRUE(costmap.Live(at));
  EXPECT_EQ(costmap.Cost(at), nav::kLethalCost);
  // They walk away: the next ray runs through their place to the wall and clears it.
  layer.AddRays({{robot, Vector2d(4.9, 2.5), true}}, 0.2);
  layer.Apply(0.2);
  EXPECT_FALSE(costmap.Live(at));
  EXPECT_LT(costmap.Cost(at), nav::kInscribedCost);
  // The wall's own return marks nothing (the static layer has it).
  EXPECT_TRUE(layer.MarkedCells().empty());
  // A sonar echo marks but never clears; a mark not seen again decays.
  layer.AddRays({{robot, Vector2d(2.0, 2.5), true}}, 1.0);
  nav::ObstacleRay sonar{robot, Vector2d(3.5, 2.5), false};
  sonar.clears = false;
  layer.AddRays({sonar}, 1.1);
  layer.Apply(1.1);
  EXPECT_TRUE(costmap.Live(*map.CellAt(2.0, 2.5)));
  layer.Apply(1.0 + options.decay_s + 0.1);
  EXPECT_FALSE(costmap.Live(*map.CellAt(2.0, 2.5)));
}

TEST(ObstacleLayer, KnowsWhatTheRaysHaveNotSeenLately) {
  const nav::OccupancyGrid map = Room(100, 100, 0.05);
  nav::Costmap costmap(map, {});
  nav::ObstacleLayer layer(costmap);  // occluded depth 0.5 m
  const Vector2d robot(1.0, 2.5);
  const auto since = [&](double x, double y, double now) {
    return layer.SecondsSinceObserved(*map.CellAt(x, y), now);
  };
  EXPECT_TRUE(std::isinf(since(2.0, 2.5, 0.0))) << "nothing seen yet";
  // A person 2 m east: the ray's cells, the person's and 0.5 m behind them are seen; beside the
  // ray and beyond the shadow, nothing.
  layer.AddRays({{robot, Vector2d(3.0, 2.5), true}}, 0.0);
  EXPECT_EQ(since(2.0, 2.5, 1.0), 1.0);
  EXPECT_EQ(since(3.0, 2.5, 1.0), 1.0);
  EXPECT_EQ(since(3.4, 2.5, 1.0), 1.0) << "behind them: their own body, or hidden by it";
  EXPECT_TRUE(std::isinf(since(3.7, 2.5, 1.0)));
  EXPECT_TRUE(std::isinf(since(2.0, 3.0, 1.0)));
  // Ages as time passes with no ray there; a later ray renews it.
  layer.AddRays({{robot, Vector2d(4.9, 2.5), false}}, 2.0);
  EXPECT_EQ(since(2.0, 2.5, 2.5), 0.5);
  EXPECT_EQ(since(3.7, 2.5, 2.5), 0.5);
  // What the caller looked at and no ray can reach counts as seen from the time it gives.
  layer.MarkObserved({*map.CellAt(2.0, 3.0)}, 3.0);
  EXPECT_EQ(since(2.0, 3.0, 4.0), 1.0);
  EXPECT_LT(since(2.0, 3.0, 2.5), 0.0) << "seen until 3.0: not unseen before then";
}

/// A person's returns: their near side, 0.3 m wide, facing -y, centred at `at`.
std::vector<Vector2d> PersonReturns(const Vector2d& at) {
  std::vector<Vector2d> r;
  for (double dx = -0.15; dx <= 0.15 + 1e-9; dx += 0.05) r.push_back(at + Vector2d(dx, -0.1));
  return r;
}

TEST(ObstacleTracks, FollowAMoverIntoABlindSectorUntilTheLasersSeeWhereItMayBe) {
  const nav::ObstacleTrackOptions options;  // predict 2 s
  nav::ObstacleTracks tracks(options);
  const double r = options.body_radius_m;
  // Seen from y < 0; what lies at x >= 3 no laser sees (a gap) until `look`.
  bool look = false;
  auto in_view = [&](const Vector2d& p) { return look || p.x() < 3.0; };
  // Walks east at 1 m/s for 1 s (7 frames at 6.66 Hz), seen.
  double t = 0.0;
  for (; t < 1.0; t += 0.15) tracks.Update(PersonReturns(Vector2d(2.0 + t, 1.0)), t, in_view);
  ASSERT_EQ(tracks.Size(), 1u);
  using Which = nav::ObstacleTracks::Which;
  EXPECT_TRUE(tracks.Phantoms(t - 0.15, Which::kUnseen).empty()) << "in view: the lasers have them";
  for (const Vector2d& p : tracks.Phantoms(t - 0.15, Which::kSeen))
    EXPECT_LE((p - Vector2d(2.0 + t - 0.15, 0.9)).norm(), r + 1e-9) << "their body round the blob";
  // Into the gap: no returns any more. Somewhere from where last seen (x 2.9) on at 1 m/s.
  for (; t < 2.0; t += 0.15) tracks.Update({}, t, in_view);
  const auto phantoms = tracks.Phantoms(t, Which::kUnseen);
  ASSERT_FALSE(phantoms.empty());
  double x_lo = INFINITY, x_hi = -INFINITY;
  for (const Vector2d& p : phantoms) x_lo = std::min(x_lo, p.x()), x_hi = std::max(x_hi, p.x());
  EXPECT_NEAR(x_lo, 2.9 - r, 0.1) << "from where last seen, less the body radius";
  EXPECT_NEAR(x_hi, 2.9 + 1.0 * (t - 0.9) + r, 0.25) << "to where they would be now";
  // It moves on for at most predict_s: a person who stopped is inside the capsule.
  for (; t < 6.0; t += 0.15) tracks.Update({}, t, in_view);
  double x_far = -INFINITY;
  for (const Vector2d& p : tracks.Phantoms(t, Which::kUnseen)) x_far = std::max(x_far, p.x());
  EXPECT_NEAR(x_far, 2.9 + options.predict_s + r, 0.25);
  // The lasers see all of the capsule and nothing there: gone.
  look = true;
  tracks.Update({}, t, in_view);
  EXPECT_EQ(tracks.Size(), 0u);
  EXPECT_TRUE(tracks.Phantoms(t).empty());
}

TEST(ObstacleTracks, AStandingThingAndAWallsSideAreNoMovers) {
  nav::ObstacleTracks tracks;
  auto blind = [](const Vector2d&) { return false; };
  // A box seen for 2 s, its blob's centre wandering by 2 cm; then out of view: its body stays
  // where it was, it does not move on.
  double t = 0.0;
  for (int k = 0; t < 2.0; t += 0.15, ++k)
    tracks.Update(PersonReturns(Vector2d(2.0 + 0.02 * (k % 2), 1.0)), t, blind);
  tracks.Update({}, t, blind);
  const auto body = tracks.Phantoms(t + 1.0, nav::ObstacleTracks::Which::kUnseen);
  ASSERT_FALSE(body.empty());
  for (const Vector2d& p : body)
    EXPECT_LE((p - Vector2d(2.0, 0.9)).norm(), nav::ObstacleTrackOptions{}.body_radius_m + 0.03);
  // A wall's side seen at 1.5 m wide, sliding along with the robot: no track at all.
  nav::ObstacleTracks wall;
  for (t = 0.0; t < 2.0; t += 0.15) {
    std::vector<Vector2d> side;
    for (double x = 0.0; x <= 1.5; x += 0.05) side.push_back(Vector2d(x + 0.35 * t, 2.0));
    wall.Update(side, t, blind);
  }
  EXPECT_EQ(wall.Size(), 0u);
}

TEST(ObstacleLayer, AReturnNextToAnEarlierMarkIsMarkedWithItsPadding) {
  // A person 2 m ahead, then (the next frame) 8 cm nearer: the new return is within the static
  // margin of the old mark, which is no wall. (Measuring that margin to every obstacle, live
  // ones included, dropped such returns, while the rays cleared the padding in front of the old
  // mark: the mark wore away from the robot's side frame by frame.)
  const nav::OccupancyGrid map = Room(100, 100, 0.05);
  nav::Costmap costmap(map, {});
  nav::ObstacleLayer layer(costmap);  // mark padding 0.10 m, static margin 0.15 m
  const Vector2d robot(1.0, 2.5);
  layer.AddRays({{robot, Vector2d(3.0, 2.5), true}}, 0.0);
  layer.Apply(0.0);
  layer.AddRays({{robot, Vector2d(2.92, 2.5), true}}, 0.15);
  layer.Apply(0.15);
  EXPECT_TRUE(costmap.Live(*map.CellAt(2.92, 2.5)));
  EXPECT_TRUE(costmap.Live(*map.CellAt(2.84, 2.5))) << "the padding in front of the new return";
  // Next to the map's wall (x 4.95 m) a return is still the wall's.
  layer.AddRays({{robot, Vector2d(4.88, 2.5), true}}, 0.3);
  layer.Apply(0.3);
  EXPECT_FALSE(costmap.Live(*map.CellAt(4.88, 2.5)));
}

TEST(ObstacleLayer, AReturnWithinTheStaticMarginOfAPostsFaceIsThePostFromEverySide) {
  // A post of one 0.10 m cell; returns 0.148 m from its square all round it (just inside the
  // 0.15 m margin: a pose 0.10 m off plus the laser's noise) are the post, not a mark,
  // whichever cell they fall in; returns 0.30 m off are marked. (With the test on cell centres
  // alone, a return 0.10 m above the post's face, 5 cm left of its corner, was marked: its cell's
  // centre is 0.224 m from the post's, and the mark's inflation closed the corridor beside the
  // post.) Also on a map whose origin is turned (the square is in the grid's axes).
  for (const double yaw : {0.0, 0.3}) {
    nav::OccupancyGrid map = Room(60, 60, 0.1);
    map.origin = Vector3d(0.5, -0.2, yaw);
    map.At({30, 30}) = nav::kOccupied;
    nav::Costmap costmap(map, {});
    nav::ObstacleLayer layer(costmap);  // static margin 0.15 m
    const Vector2d centre = map.CellCenter({30, 30});
    const Eigen::Rotation2Dd map_R_grid(yaw);
    for (int k = 0; k < 72; ++k) {
      const double a = 2.0 * M_PI * k / 72.0;
      const Vector2d u(std::cos(a), std::sin(a));  // grid axes
      // The point at `d` from the square along u from the square's boundary.
      auto at = [&](double d) {
        const Vector2d edge = u * (0.05 / std::max(std::abs(u.x()), std::abs(u.y())));
        return Vector2d(centre + map_R_grid * (edge + d * u));
      };
      EXPECT_TRUE(layer.IsMapWall(at(0.148))) << "at " << k * 5 << " deg, yaw " << yaw;
      EXPECT_FALSE(layer.IsMapWall(at(0.30))) << "at " << k * 5 << " deg, yaw " << yaw;
    }
    // The corridor test's marked return, relative to its post.
    EXPECT_TRUE(layer.IsMapWall(centre + map_R_grid * Vector2d(-0.055, 0.152)));
  }
}

TEST(ObstacleLayer, TheMeshsMarksStayWhenTheLasersPassUnderThem) {
  const nav::OccupancyGrid map = Room(100, 100, 0.05);
  nav::Costmap costmap(map, {});
  nav::ObstacleLayer layer(costmap);
  // A table top seen by the mesh at (3, 2.5); the lasers pass under it to the wall.
  layer.SetSurfaces({Vector2d(3.0, 2.5)}, Vector2d(1.0, 2.5), 3.0, 0.0);
  layer.AddRays({{Vector2d(1.0, 2.5), Vector2d(4.9, 2.5), true}}, 0.1);
  layer.Apply(0.1);
  EXPECT_TRUE(costmap.Live(*map.CellAt(3.0, 2.5)));
  // The next mesh no longer has it: gone.
  layer.SetSurfaces({}, Vector2d(1.0, 2.5), 3.0, 5.0);
  layer.Apply(5.0);
  EXPECT_FALSE(costmap.Live(*map.CellAt(3.0, 2.5)));
}

TEST(SiteObstacles, AWalkerWalksPausesAndTurnsBack) {
  const sim::SiteObstaclesOptions options = OneWalker({Vector2d(0, 0), Vector2d(4, 0)}, 1.0, 2.0);
  ASSERT_TRUE(options.Validate().ok);
  const sim::SiteObstacles obstacles(options);
  EXPECT_NEAR(obstacles.WalkerPose(0, 1.0).x(), 1.0, 1e-9);
  EXPECT_NEAR(obstacles.WalkerPose(0, 5.0).x(), 4.0, 1e-9);  // standing at the far end
  EXPECT_NEAR(obstacles.WalkerPose(0, 7.0).x(), 3.0, 1e-9);  // on the way back
  EXPECT_NEAR(std::abs(obstacles.WalkerPose(0, 7.0).z()), M_PI, 1e-9);
  EXPECT_TRUE(obstacles.Occupied(Vector2d(1.0, 0.1), 1.0));
  EXPECT_FALSE(obstacles.Occupied(Vector2d(1.0, 0.1), 3.0));
  EXPECT_NEAR(obstacles.RayCast(Vector2d(1.0, -2.0), Vector2d(0, 1), 5.0, 1.0, 0.04), 2.0 - 0.225,
              1e-9);
  // With a robot standing in their way at x = 3 m: they stop 0.8 m short of it, wait, then
  // give way (back the way they came until 1.8 m from it), and come on again.
  sim::SiteObstacles stepped(options);
  const Vector2d robot(3.0, 0.0);
  double waited = 0.0, nearest = INFINITY, farthest_after = 0.0, t = 0.0;
  for (; t < 12.0; t += 0.01) {
    stepped.StepWalkers(0.01, robot, 0.8);
    const double d = (stepped.BoxesAt(t).back().centre - robot).norm();  // on its own clock
    nearest = std::min(nearest, d);
    if (std::abs(d - 0.8) < 0.02) waited += 0.01;
    if (waited > 2.9) farthest_after = std::max(farthest_after, d);
  }
  EXPECT_GT(nearest, 0.8 - 0.011);
  EXPECT_GE(waited, sim::kWalkerPatienceS - 0.05);
  EXPECT_GT(farthest_after, 0.8 + sim::kWalkerGiveWayM - 0.02) << "they should have given way";

  sim::SiteObstaclesOptions bad;
  bad.walkers.push_back(sim::Walker{});
  EXPECT_FALSE(bad.Validate().ok);
  bad.walkers[0].waypoints = {Vector2d(0, 0)};
  bad.walkers[0].speed_mps = 5.0;
  EXPECT_NE(bad.Validate().message.find("speed"), std::string::npos);
}

TEST(SiteObstacles, APersonStepsRoundARobotThatStaysInTheirWay) {
  const sim::SiteObstaclesOptions options = OneWalker({Vector2d(0, 0), Vector2d(4, 0)}, 1.0, 2.0);
  // The robot stands on their line at x = 3 m: they wait, give way once, come again, wait, then
  // step round it (to their left: it stands on their line) and pass it, never nearer than
  // 0.8 m; once it is behind them they step back onto their line. On their way back it is in
  // their way again: round it again, and home (0, 0) by t = 24 s.
  {
    sim::SiteObstacles stepped(options);
    const Vector2d robot(3.0, 0.0);
    double nearest = INFINITY, farthest_x = 0.0, side_when_level = 0.0;
    for (double t = 0.0; t < 24.0; t += 0.01) {
      stepped.StepWalkers(0.01, robot, 0.8);
      const Vector2d at = stepped.BoxesAt(t).back().centre;
      nearest = std::min(nearest, (at - robot).norm());
      farthest_x = std::max(farthest_x, at.x());
      if (std::abs(at.x() - robot.x()) < 0.02) side_when_level = std::max(side_when_level, at.y());
    }
    EXPECT_GT(nearest, 0.8 - 0.011);
    EXPECT_GT(farthest_x, 3.9) << "they should have passed the robot to the end of their way";
    EXPECT_GT(side_when_level, 0.8 + sim::kWalkerRoundMarginM - 0.02);
    const Vector2d last = stepped.BoxesAt(24.0).back().centre;
    EXPECT_NEAR(last.y(), 0.0, 1e-9) << "back on their line once the robot is behind them";
    EXPECT_LT(last.x(), 0.5);
  }
  // Pinned: they stand at the end of their way (4, 0) when the robot steps up 0.61 m from them,
  // on the way they will walk back. Backing off is towards it too: they step round it at once
  // after their patience, on the side away from it (-y), and walk on.
  {
    sim::SiteObstacles stepped(options);
    const Vector2d robot(3.4, 0.1);
    double nearest = INFINITY, side_when_level = INFINITY, t = 0.0;
    for (; t < 4.2; t += 0.01) stepped.StepWalkers(0.01, Vector2d(20.0, 20.0), 0.8);
    const double start = (stepped.BoxesAt(t).back().centre - robot).norm();
    ASSERT_NEAR(start, 0.61, 0.01);
    for (; t < 14.0; t += 0.01) {
      stepped.StepWalkers(0.01, robot, 0.8);
      const Vector2d at = stepped.BoxesAt(t).back().centre;
      nearest = std::min(nearest, (at - robot).norm());
      if (std::abs(at.x() - robot.x()) < 0.02) side_when_level = std::min(side_when_level, at.y());
    }
    EXPECT_GT(nearest, start - 0.011) << "never nearer the robot than when it stepped up";
    EXPECT_LT(side_when_level, robot.y() - (0.8 + sim::kWalkerRoundMarginM - 0.02));
    EXPECT_LT(stepped.BoxesAt(t).back().centre.x(), 2.0) << "they should have walked on";
    // Pinned on their way back, 0.2 m from its end: backing off takes them only to the end,
    // 0.9 m from the robot, not clear of it; they step round it (not back and stand).
    sim::SiteObstacles returning(options);
    const Vector2d ahead(3.1, 0.0);
    for (t = 0.0; t < 6.2; t += 0.01) returning.StepWalkers(0.01, Vector2d(20.0, 20.0), 0.8);
    ASSERT_NEAR(returning.BoxesAt(t).back().centre.x(), 3.8, 0.011);
    for (; t < 14.0; t += 0.01) returning.StepWalkers(0.01, ahead, 0.8);
    EXPECT_LT(returning.BoxesAt(t).back().centre.x(), 2.0) << "they should have walked on";
    // With no floor to either side (a corridor as wide as they are), they stand and wait in it.
    sim::SiteObstacles narrow(options);
    const auto corridor = [](const Vector2d& p) { return std::abs(p.y()) < 0.05; };
    for (t = 0.0; t < 4.2; t += 0.01) narrow.StepWalkers(0.01, Vector2d(20.0, 20.0), 0.8, corridor);
    for (; t < 14.0; t += 0.01) narrow.StepWalkers(0.01, robot, 0.8, corridor);
    EXPECT_NEAR(narrow.BoxesAt(t).back().centre.x(), 4.0, 1e-9);
    EXPECT_LT(std::abs(narrow.BoxesAt(t).back().centre.y()), 0.05);
  }
}

TEST(BaseSensors, TheKeysAreNaoqisAndTheSimulatedLasersSeeABoxWhereItStands) {
  ASSERT_EQ(sdk::BaseSensorKeys().size(), 92u);
  EXPECT_EQ(sdk::LaserKeys()[0],
            "Device/SubDeviceList/Platform/LaserSensor/Front/Horizontal/Seg01/X/Sensor/Value");
  EXPECT_EQ(sdk::LaserKeys()[89],
            "Device/SubDeviceList/Platform/LaserSensor/Right/Horizontal/Seg15/Y/Sensor/Value");
  EXPECT_EQ(sdk::SonarKeys()[1], "Device/SubDeviceList/Platform/Back/Sonar/Sensor/Value");
  // An empty 20 x 20 m hall, a 1 m box 2 m ahead of the robot.
  const nav::OccupancyGrid hall = Room(400, 400, 0.05);
  sim::SiteObstaclesOptions boxes;
  boxes.boxes.push_back({Vector2d(12.5, 10.0), 1.0, 1.0, 0.0, 1.0});
  const sim::SiteObstacles obstacles(boxes);
  sim::SimMemory memory;
  sim::SimPepperOptions po;
  po.initial_map_pose = Vector3d(10.0, 10.0, 0.0);
  sim::SimPepper pepper(po, memory);
  sim::SimBaseSensorsOptions so;
  so.laser_noise_m = 0.0;
  sim::SimBaseSensors sensors(so, {}, hall, &obstacles, pepper, memory);
  auto values = sdk::ReadBaseSensorValues(memory);
  ASSERT_TRUE(values.ok()) << values.error();
  auto scan = sdk::DecodeBaseScan(*values, {});
  ASSERT_TRUE(scan.ok()) << scan.error();
  // Front laser: the segments that look at the box (+-14 deg at 2 m) see its face at x = 12.0.
  int hits_on_face = 0;
  for (int k = 0; k < sdk::kLaserSegments; ++k) {
    const sdk::SensorRay& ray = scan->rays[static_cast<std::size_t>(k)];
    if (ray.hit && std::abs(ray.end.x() - 2.0) < 0.01) ++hits_on_face;
  }
  EXPECT_GE(hits_on_face, 5);
  EXPECT_EQ(scan->laser_returns, hits_on_face);  // the hall's walls are beyond 3 m
  // The side lasers look left and right (1.757 rad): nothing within 3 m there.
  for (std::size_t i = 15; i < 45; ++i) EXPECT_FALSE(scan->rays[i].hit);
  // The front sonar's nearest echo: the box's face, 2 m - 0.07 m from the sonar.
  const sdk::SensorRay& sonar = scan->rays[45];
  ASSERT_TRUE(sonar.sonar);
  EXPECT_NEAR((sonar.end - sonar.origin).norm(), 2.0 - 0.0699, 0.03);
  // A stalled sensor leaves its values in memory as they were.
  sensors.SetStalled(true);
  pepper.AddStepListener([&](double now) { sensors.OnStep(now); });
  pepper.move(0.2, 0.0, 0.0);
  pepper.Advance(1.0);
  EXPECT_EQ(*sdk::ReadBaseSensorValues(memory), *values);
  // Bad input: the wrong count, a value that is not a number.
  EXPECT_FALSE(sdk::DecodeBaseScan({1.0, 2.0}, {}).ok());
  memory.insertData(sdk::LaserKeys()[3], "x");
  EXPECT_NE(sdk::ReadBaseSensorValues(memory).error().find("not a number"), std::string::npos);
}

/// The navigator driving the simulated Pepper on `map` among `obstacles`, reading its lasers
/// through ALMemory every control period (the true pose: this tests the navigator, not the
/// localizer).
struct Drive {
  Drive(const nav::OccupancyGrid& map, const sim::SiteObstaclesOptions& obstacles_options,
        const Vector3d& start, const service::NavigatorOptions& options)
      : map_(map), obstacles(obstacles_options) {
    sim::SimPepperOptions po;
    po.initial_map_pose = start;
    po.is_occupied = [this](double x, double y) {
      const auto c = map_.CellAt(x, y);
      return !c || map_.At(*c) != nav::kFree || obstacles.Occupied(Vector2d(x, y), pepper->Now());
    };
    pepper = std::make_unique<sim::SimPepper>(po, memory);
    sensors = std::make_unique<sim::SimBaseSensors>(
        sim::SimBaseSensorsOptions{}, sdk::BaseSensorSpec{}, map_, &obstacles, *pepper, memory);
    pepper->AddStepListener([this](double now) { sensors->OnStep(now); });
    pepper->wakeUp();
    nav::CostmapOptions costmap;
    costmap.inscribed_radius_m = 0.35;
    navigator = std::make_unique<service::Navigator>(map_, costmap, nav::DwaOptions{}, options);
  }
  Vector3d Pose() const { return geometry::ToPlanar(pepper->TrueMapTFoot()); }
  /// People keep 0.8 m from the robot, wait for it, give way and step round it, as on the
  /// simulated site (sim::SiteObstacles::StepWalkers; without it they walk their waypoints
  /// whatever it does).
  void PeopleKeepClear() {
    pepper->AddStepListener([this, walkable = sim::OnFreeFloor(map_)](double) {
      obstacles.StepWalkers(pepper->StepSeconds(), Pose().head<2>(), 0.8, walkable);
    });
  }
  /// What the navigator is told: the true pose plus `pose_error` (a localization that is off).
  Vector3d Localized() const { return Pose() + pose_error; }
  Vector3d pose_error = Vector3d::Zero();
  /// Drives until the goal ends (reached or blocked) or `timeout_s`; every cycle's kind.
  std::vector<service::Navigator::Cycle> Run(const Vector3d& goal, double timeout_s) {
    std::vector<service::Navigator::Cycle> cycles;
    EXPECT_TRUE(navigator->Start(Localized().head<2>(), goal).ok());
    const double end = pepper->Now() + timeout_s;
    while (pepper->Now() < end) {
      cycles.push_back(Cycle());
      const auto& c = cycles.back();
      if (c.kind == service::Navigator::Cycle::Kind::kGoalReached ||
          c.kind == service::Navigator::Cycle::Kind::kBlocked)
        break;
    }
    return cycles;
  }
  /// Reads the lasers into the navigator and its layer, sends `command` (vx, vy, wz: robot
  /// frame) and lets 0.1 s pass: the robot moved by hand, with no goal.
  void ScanAndMove(const Vector3d& command) {
    const std::vector<double> v = pepper->getRobotVelocity();
    auto values = sdk::ReadBaseSensorValues(memory);
    if (values.ok()) {
      auto scan = sdk::DecodeBaseScan(*values, {});
      if (scan.ok())
        navigator->AddBaseScan(*scan, Localized(), Vector3d(v[0], v[1], v[2]), pepper->Now());
    }
    navigator->UpdateLayer(pepper->Now());
    pepper->move(command.x(), command.y(), command.z());
    pepper->Advance(0.1);
  }
  /// One control cycle: read the lasers, update the layer, step the navigator, command the
  /// base, and let 0.1 s pass (not after the goal ended).
  service::Navigator::Cycle Cycle() {
    const std::vector<double> v = pepper->getRobotVelocity();
    const Vector3d velocity(v[0], v[1], v[2]);
    auto values = sdk::ReadBaseSensorValues(memory);
    if (values.ok()) {
      auto scan = sdk::DecodeBaseScan(*values, {});
      if (scan.ok()) navigator->AddBaseScan(*scan, Localized(), velocity, pepper->Now());
    }
    navigator->UpdateLayer(pepper->Now());
    const service::Navigator::Cycle c = navigator->Step(Localized(), velocity, pepper->Now(), 0.35);
    if (c.kind == service::Navigator::Cycle::Kind::kMove) {
      pepper->move(c.command.vx, c.command.vy, c.command.wz);
    } else {
      pepper->stopMove();
    }
    if (c.kind != service::Navigator::Cycle::Kind::kGoalReached &&
        c.kind != service::Navigator::Cycle::Kind::kBlocked)
      pepper->Advance(0.1);
    return c;
  }
  const nav::OccupancyGrid& map_;
  sim::SiteObstacles obstacles;
  sim::SimMemory memory;
  std::unique_ptr<sim::SimPepper> pepper;
  std::unique_ptr<sim::SimBaseSensors> sensors;
  std::unique_ptr<service::Navigator> navigator;
};

/// Drives to (8, 3) in TwoRooms' right room (from wherever `drive` starts, in the left one):
/// it must get there, untouched, within 120 s; every cycle.
std::vector<service::Navigator::Cycle> ThroughTheDoorway(Drive& drive) {
  const auto cycles = drive.Run(Vector3d(8.0, 3.0, 0.0), 120.0);
  EXPECT_FALSE(cycles.empty());
  if (!cycles.empty()) {
    EXPECT_EQ(cycles.back().kind, service::Navigator::Cycle::Kind::kGoalReached)
        << cycles.back().reason;
  }
  EXPECT_EQ(drive.pepper->CollisionCount(), 0);
  return cycles;
}

/// The cycles whose reason says the robot waits.
int WaitingCycles(const std::vector<service::Navigator::Cycle>& cycles) {
  int waited = 0;
  for (const auto& c : cycles) waited += c.reason.rfind("waiting:", 0) == 0 ? 1 : 0;
  return waited;
}

TEST(Navigator, ATurnInPlaceTakesNoReturnFromBeyondWhereItPlacesThemWell) {
  // A 5 x 5 m room and nothing in it: the walls 2.45 m from the robot at its middle. Turning
  // at up to 1 rad/s, the returns are placed well only within turn_tolerance_m / (w latency)
  // (1 m at 1 rad/s); farther rays clear to there and return nothing. Taken as returns, their
  // cut ends (free floor 1-2 m out, sweeping round with the robot) went to DWA as points to
  // keep off and to the tracker as things that move.
  const nav::OccupancyGrid map = Room(100, 100, 0.05);
  Drive drive(map, {}, Vector3d(2.5, 2.5, 0.0), service::NavigatorOptions{});
  int turning_frames = 0;
  for (int k = 0; k < 40; ++k) {
    drive.ScanAndMove(Vector3d(0.0, 0.0, 1.0));
    if (std::abs(drive.pepper->getRobotVelocity()[2]) > 0.2) ++turning_frames;
    for (const Vector2d& p : drive.navigator->LastReturns()) {
      const auto cell = map.CellAt(p.x(), p.y());
      if (!cell) continue;  // just past the border wall
      ASSERT_LT(drive.navigator->CostmapInUse().StaticObstacleDistance(*cell), 0.25)
          << "a return at (" << p.x() << ", " << p.y() << "), in the room's middle, at step " << k;
    }
  }
  EXPECT_GT(turning_frames, 20);
}

TEST(Navigator, WaitsForAPersonInTheDoorwayTheRobotWantsThenGoesThrough) {
  // Two 5 x 6 m rooms, a 1 m doorway; a person walks into the doorway and stands there 12 s.
  const nav::OccupancyGrid map = TwoRooms(200, 120, 0.05, 20);
  // Up to the doorway's middle.
  const auto people = OneWalker({Vector2d(5.0, 1.0), Vector2d(5.0, 3.0)}, 1.0, 12.0);
  service::NavigatorOptions options;
  options.blocked_wait_s = 30.0;
  Drive drive(map, people, Vector3d(2.0, 3.0, 0.0), options);
  const auto cycles = ThroughTheDoorway(drive);
  EXPECT_GT(WaitingCycles(cycles), 20) << "the robot should have waited for the person (>2 s)";
  EXPECT_LT((drive.Pose().head<2>() - Vector2d(8.0, 3.0)).norm(), 0.11);
}

TEST(Navigator, GoesOnTowardsAPersonInTheCorridorStopsShortAndGoesOnWhenTheyStepAside) {
  // An 11 x 1.4 m corridor; a person steps into its middle at x = 6 m, stands there 20 s, and
  // steps back to the side (y 0.2 m, where the robot can pass).
  const nav::OccupancyGrid map = Room(220, 28, 0.05);
  const auto people = OneWalker({Vector2d(6.0, 0.2), Vector2d(6.0, 0.7)}, 1.0, 20.0);
  service::NavigatorOptions options;
  options.blocked_wait_s = 40.0;
  Drive drive(map, people, Vector3d(1.0, 0.7, 0.0), options);
  ASSERT_TRUE(drive.navigator->Start(drive.Pose().head<2>(), Vector3d(10.0, 0.7, 0.0)).ok());
  // Where the robot stood while the person stood in its way, and when it moved again.
  double x_while_blocked = NAN, moved_again_s = NAN, t = 0.0, nearest_x = 0.0;
  bool reached = false;
  for (; t < 60.0 && !reached; t = drive.pepper->Now()) {
    const auto c = drive.Cycle();
    reached = c.kind == service::Navigator::Cycle::Kind::kGoalReached;
    ASSERT_NE(c.kind, service::Navigator::Cycle::Kind::kBlocked) << c.reason;
    if (t < 20.5) nearest_x = std::max(nearest_x, drive.Pose().x());
    if (t > 18.0 && t < 20.5) {
      EXPECT_TRUE(c.waiting) << "t " << t << ": " << c.reason;
      x_while_blocked = drive.Pose().x();
    }
    if (t > 20.6 && std::isnan(moved_again_s) && drive.Pose().x() > x_while_blocked + 0.02)
      moved_again_s = t;
  }
  EXPECT_TRUE(reached);
  EXPECT_EQ(drive.pepper->CollisionCount(), 0);
  // It went on from where it first saw the person (up to the lasers' 3 m) to about 1 m from
  // their centre: approach_stop_m short of the blocked point, which is the robot's inscribed
  // radius and the marks' padding (0.45 m) beyond the person's 0.15 m half depth.
  EXPECT_GT(6.0 - nearest_x, 0.8) << "too close to the person";
  EXPECT_LT(6.0 - nearest_x, 1.4) << "the robot stopped where it first saw the person";
  // After give_way_after_s it backed off to give_way_m from the nearest mark (the person's
  // near side and its padding, 0.25 m before their centre), and waited there.
  const double gap = 6.0 - x_while_blocked;
  EXPECT_GT(gap, options.give_way_m) << "did not give way";
  EXPECT_LT(gap, options.give_way_m + 0.4) << "backed off further than giving way needs";
  // The person is out of the way at 21.1 s (y = 0.2 m): the robot goes on within a laser frame
  // and a control period or three (a plan is taken in the cycle after the one that asks for it),
  // not at the next replanning.
  ASSERT_FALSE(std::isnan(moved_again_s));
  EXPECT_LT(moved_again_s, 21.1 + 0.6);
}

TEST(Navigator, KeepsOffAPostWhenItsPoseIsOffTowardsIt) {
  // A 1 m corridor with a post of one map cell in it, leaving 0.7 m; the localized pose 0.06,
  // 0.08 and 0.10 m (the demo's bound) off the truth, towards the post. Against the map alone
  // the base passes that much nearer the post than DWA's 0.28 m, inside its own 0.25 m radius
  // at 0.10 m; against what the lasers return (right relative to the robot) it keeps off.
  nav::OccupancyGrid map = Room(80, 12, 0.1);  // free y: [0.1, 1.1]
  map.At({40, 3}) = nav::kOccupied;            // the post: [4.0, 4.1] x [0.3, 0.4]
  for (const double error_m : {0.06, 0.08, 0.10}) {
    SCOPED_TRACE(::testing::Message() << "the pose " << error_m << " m off");
    Drive drive(map, {}, Vector3d(1.0, 0.65, 0.0), service::NavigatorOptions{});
    drive.pose_error = Vector3d(0.0, error_m, 0.0);  // it believes it is further from the post
    const Vector3d goal(7.0, 0.75, 0.0);             // localized
    double nearest = INFINITY;
    bool reached = false;
    int stood = 0;  // cycles waiting or creeping (slower than half a period's acceleration)
    ASSERT_TRUE(drive.navigator->Start(drive.Localized().head<2>(), goal).ok());
    for (int i = 0; i < 600 && !reached; ++i) {
      const service::Navigator::Cycle c = drive.Cycle();
      reached = c.kind == service::Navigator::Cycle::Kind::kGoalReached;
      stood +=
          !reached &&
          (c.kind != service::Navigator::Cycle::Kind::kMove ||
           (std::hypot(c.command.vx, c.command.vy) < 0.015 && std::abs(c.command.wz) < 0.0375));
      const Vector2d p = drive.Pose().head<2>();
      nearest = std::min(nearest, std::hypot(std::max({4.0 - p.x(), 0.0, p.x() - 4.1}),
                                             std::max({0.3 - p.y(), 0.0, p.y() - 0.4})));
    }
    EXPECT_TRUE(reached);
    EXPECT_EQ(drive.pepper->CollisionCount(), 0);
    EXPECT_GE(nearest, 0.25 + 0.01) << "the base came within " << nearest << " m of the post";
    // Nor does it stand beside the post: the post's returns 0.10 m off its face are the post
    // (the static layer's), not a mark whose inflation closes the way (it waited 20 s for such
    // a mark to decay in the lasers' gap). Except at 0.10 m: the map's wall across the
    // corridor, placed 0.10 m nearer by the pose, and the post's remembered returns (in the
    // gap beside the base as it comes level) leave DWA 4 cm, less the returns' noise: it stands
    // until it forgets them (wall_return_memory_s; 17 s in session 17, when the memory became
    // 20 s; at 2 s it had passed, having forgotten the post beside it).
    EXPECT_LE(stood, error_m < 0.09 ? 10 : 200) << "cycles standing";
  }
}

/// A 12 x 8 m room round a 8 x 5 m block: a 1.45 m corridor along the bottom (the short way,
/// y 0.05-1.5 m) and the long way round the block's other three sides.
nav::OccupancyGrid RoundTheBlock() {
  nav::OccupancyGrid g = Room(240, 160, 0.05);
  for (int y = 30; y < 130; ++y)
    for (int x = 40; x < 200; ++x) g.At({x, y}) = nav::kOccupied;
  return g;
}

/// Drives from (3, 0.75) to (9, 0.75) along the corridor or round the block.
struct RoundTrip {
  bool reached = false;
  double arrived_s = NAN;         ///< when the goal ended
  double waited_from_s = NAN;     ///< the first cycle that waited for the way
  double took_way_round_s = NAN;  ///< the first replan after the way round was weighed
  double went_round_s = NAN;      ///< when the robot first went up the block's side
  double max_y = 0.0;             ///< (m) the furthest up it went
  /// The last reason that named the way round before it was taken (the robot's wait for it
  /// grows as it goes on towards where the way is closed: the way round starts further back).
  std::string detour_reason;
};
RoundTrip DriveRoundTheBlock(const sim::SiteObstaclesOptions& obstacles) {
  const nav::OccupancyGrid map = RoundTheBlock();
  Drive drive(map, obstacles, Vector3d(3.0, 0.75, 0.0), service::NavigatorOptions{});
  RoundTrip trip;
  EXPECT_TRUE(drive.navigator->Start(drive.Pose().head<2>(), Vector3d(9.0, 0.75, 0.0)).ok());
  while (drive.pepper->Now() < 300.0 && !trip.reached) {
    const auto c = drive.Cycle();
    EXPECT_NE(c.kind, service::Navigator::Cycle::Kind::kBlocked) << c.reason;
    if (c.kind == service::Navigator::Cycle::Kind::kBlocked) break;
    trip.reached = c.kind == service::Navigator::Cycle::Kind::kGoalReached;
    if (std::isnan(trip.waited_from_s) && c.waiting) trip.waited_from_s = drive.pepper->Now();
    if (std::isnan(trip.took_way_round_s) && c.replanned && !trip.detour_reason.empty())
      trip.took_way_round_s = drive.pepper->Now();
    if (std::isnan(trip.took_way_round_s) &&
        c.reason.find("the way around is") != std::string::npos)
      trip.detour_reason = c.reason;
    const Vector3d p = drive.Pose();
    trip.max_y = std::max(trip.max_y, p.y());
    if (std::isnan(trip.went_round_s) && p.y() > 1.7) trip.went_round_s = drive.pepper->Now();
  }
  trip.arrived_s = drive.pepper->Now();
  EXPECT_EQ(drive.pepper->CollisionCount(), 0);
  return trip;
}

TEST(Navigator, WaitsForAPersonInTheCorridorRatherThanGoRoundTheBlock) {
  // A person stands in the corridor's middle at x = 6 m for 30 s, then steps to its side. The
  // way round is about 20 m (57 s) longer: the robot waits (before, it went round after 8 s).
  sim::SiteObstaclesOptions person = OneWalker({Vector2d(6.0, 0.75), Vector2d(6.0, 1.3)}, 1.0, 1e4);
  person.walkers[0].start_s = 30.0;
  const RoundTrip trip = DriveRoundTheBlock(person);
  EXPECT_TRUE(trip.reached);
  ASSERT_FALSE(trip.detour_reason.empty()) << "the robot never weighed the way round";
  EXPECT_TRUE(std::isnan(trip.went_round_s)) << "went round at " << trip.went_round_s << " s";
  EXPECT_LT(trip.max_y, 1.5);
  EXPECT_LT(trip.arrived_s, 30.0 + 6.0 / 0.35 + 10.0);  // the wait, the drive, turning and braking
}

TEST(Navigator, GoesRoundTheBlockWhenABoxStaysAsLongAsTheWayRoundWouldAdd) {
  // A trolley across the corridor for good: the robot waits as long as the way round adds
  // (its extra length at 0.35 m/s, the reason says how long), then goes round.
  sim::SiteObstaclesOptions trolley;
  trolley.boxes.push_back({Vector2d(6.0, 0.75), 0.5, 1.45, 0.0, 1.0});
  const RoundTrip trip = DriveRoundTheBlock(trolley);
  EXPECT_TRUE(trip.reached);
  ASSERT_FALSE(trip.detour_reason.empty());
  const auto after = trip.detour_reason.find("taken after ");
  ASSERT_NE(after, std::string::npos) << trip.detour_reason;
  const double wait_s = std::stod(trip.detour_reason.substr(after + 12));
  EXPECT_GT(wait_s, 45.0) << trip.detour_reason;  // about 20 m at 0.35 m/s
  EXPECT_LT(wait_s, 75.0) << trip.detour_reason;
  ASSERT_FALSE(std::isnan(trip.went_round_s));
  // It took the way round that long after it began to wait (plans come every 1 s), then went
  // up the side 2 m behind the start.
  EXPECT_NEAR(trip.took_way_round_s - trip.waited_from_s, wait_s, 1.5);
  EXPECT_GT(trip.went_round_s, trip.took_way_round_s);
  EXPECT_GT(trip.max_y, 6.5);  // along the top
}

/// One control cycle at `t` of a robot the test holds at `pose` whose front laser sees `rays`:
/// each one's end (foot frame, from the laser at (0.056, 0)) and whether it hit something.
service::Navigator::Cycle StandAndSee(service::Navigator& navigator, const Vector3d& pose,
                                      const std::vector<std::pair<Vector2d, bool>>& rays,
                                      double t) {
  sdk::BaseScan scan;
  for (const auto& [end, hit] : rays) {
    sdk::SensorRay ray;
    ray.origin = Vector2d(0.056, 0.0);
    ray.end = end;
    ray.hit = hit;
    scan.rays.push_back(ray);
  }
  navigator.AddBaseScan(scan, pose, Vector3d::Zero(), t);
  navigator.UpdateLayer(t);
  return navigator.Step(pose, Vector3d::Zero(), t, 0.35);
}

/// Checks that the robot went round (the first replan after the way round was weighed, at
/// `took_way_round_s`) when the last reason that weighed it (`reason`) said it would.
void ExpectWentRoundWhenDue(double took_way_round_s, const std::string& reason) {
  ASSERT_FALSE(std::isnan(took_way_round_s)) << "never went round; last: " << reason;
  const auto after = reason.find("taken after ");
  ASSERT_NE(after, std::string::npos) << reason;
  EXPECT_NEAR(took_way_round_s, std::stod(reason.substr(after + 12)), 1.5) << reason;
}

TEST(Navigator, AWayThatOpensForAMomentDoesNotRestartTheWaitForTheWayRound) {
  // The robot stands in the corridor at x = 4.5 m; a person across it at x = 6 m for 5 s at a
  // time, then out of the way for one laser frame (their marks cleared), then back. The way
  // round adds about 20 m (57 s): the robot takes it after that long in all, not never (each
  // moment open had restarted the wait).
  const nav::OccupancyGrid map = RoundTheBlock();
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  service::Navigator navigator(map, costmap, {});
  const Vector3d pose(4.5, 0.75, 0.0);
  ASSERT_TRUE(navigator.Start(pose.head<2>(), Vector3d(9.0, 0.75, 0.0)).ok());
  double took_way_round_s = NAN;
  std::string reason;
  for (double t = 0.0; t < 120.0 && std::isnan(took_way_round_s); t += 0.1) {
    const bool open = std::fmod(t, 5.0) > 4.85;   // one frame in 5 s
    std::vector<std::pair<Vector2d, bool>> rays;  // the robot at `pose` faces +x
    for (double y = -0.65; y <= 0.65 + 1e-9; y += 0.05)
      rays.emplace_back(Vector2d(open ? 2.5 : 1.5, y), !open);
    const auto c = StandAndSee(navigator, pose, rays, t);
    ASSERT_NE(c.kind, service::Navigator::Cycle::Kind::kBlocked) << c.reason;
    if (c.reason.find("the way around is") != std::string::npos) reason = c.reason;
    if (c.replanned && !reason.empty()) took_way_round_s = t;
  }
  ExpectWentRoundWhenDue(took_way_round_s, reason);
}

TEST(Navigator, AWayThatKeepsOpeningForAMomentEndsBlockedWhenTheRobotGetsNoNearer) {
  // A dead-end corridor (1.6 m wide, no way round); the robot stands at x = 4.5 m, the goal at
  // x = 9 m. A person across it at x = 6 m for 5 s at a time, then out of the way for one laser
  // frame, then back. Each moment open restarts the waits for "blocked" (blocked_wait_s,
  // mover_blocked_wait_s): without no_progress_blocked_s the goal never ended (one way a demo
  // run, not traced, could have waited its 400 s). The robot gets no nearer: the goal ends
  // "blocked" after no_progress_blocked_s.
  const nav::OccupancyGrid map = Room(240, 32, 0.05);
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  service::NavigatorOptions options;
  service::Navigator navigator(map, costmap, {}, options);
  const Vector3d pose(4.5, 0.8, 0.0);
  ASSERT_TRUE(navigator.Start(pose.head<2>(), Vector3d(9.0, 0.8, 0.0)).ok());
  double blocked_s = NAN;
  std::string reason;
  int opened = 0;
  for (double t = 0.0; t < 1.5 * options.no_progress_blocked_s && std::isnan(blocked_s); t += 0.1) {
    const bool open = std::fmod(t, 5.0) > 4.85;   // one frame in 5 s
    std::vector<std::pair<Vector2d, bool>> rays;  // the robot at `pose` faces +x
    for (double y = -0.7; y <= 0.7 + 1e-9; y += 0.05)
      rays.emplace_back(Vector2d(open ? 2.5 : 1.5, y), !open);
    const auto c = StandAndSee(navigator, pose, rays, t);
    opened += c.kind == service::Navigator::Cycle::Kind::kMove && !c.waiting ? 1 : 0;
    if (c.kind == service::Navigator::Cycle::Kind::kBlocked) {
      blocked_s = t;
      reason = c.reason;
    }
  }
  EXPECT_GT(opened, 10) << "the way opened for a moment, again and again";
  ASSERT_FALSE(std::isnan(blocked_s)) << "never ended";
  EXPECT_NEAR(blocked_s, options.no_progress_blocked_s, 2.0) << reason;
  EXPECT_NE(reason.find("no nearer"), std::string::npos) << reason;
  const auto at = reason.find("closed at (");
  ASSERT_NE(at, std::string::npos) << reason;
  EXPECT_NEAR(std::stod(reason.substr(at + 11)), 5.7, 0.4)
      << "where: before the person, " << reason;
}

TEST(Navigator, AReplanThatSlipsPastForAMomentDoesNotRestartTheWaitForTheWayRound) {
  // A 3 m corridor (RoundTheBlock's, widened); the robot stands at x = 4.5 m. People stand
  // across it 1.5 m ahead, wall to wall, for 4 s at a time, then for 1 s leave 1.1 m free at
  // its top (then at its bottom, and so on): a replan slips past them (a path a little longer,
  // taken after the seconds that adds), and they close it again. The way round the block adds
  // about 18 m: the robot takes it after that long in all (each slip had restarted the wait: a
  // demo run waited 47 s in a crossing for a way round it should have taken after 16 s).
  nav::OccupancyGrid map = Room(240, 160, 0.05);
  for (int y = 62; y < 130; ++y)
    for (int x = 40; x < 200; ++x) map.At({x, y}) = nav::kOccupied;
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  service::Navigator navigator(map, costmap, {});
  const Vector3d pose(4.5, 1.5, 0.0);
  ASSERT_TRUE(navigator.Start(pose.head<2>(), Vector3d(9.0, 1.5, 0.0)).ok());
  double took_way_round_s = NAN;
  int slips = 0;
  std::string reason;
  for (double t = 0.0; t < 150.0 && std::isnan(took_way_round_s); t += 0.1) {
    const bool slip = std::fmod(t, 5.0) > 3.95;
    const double side = std::fmod(t, 10.0) < 5.0 ? 1.0 : -1.0;  // the top, then the bottom
    std::vector<std::pair<Vector2d, bool>> rays;                // the robot at `pose` faces +x
    for (double y = -1.45; y <= 1.45 + 1e-9; y += 0.05) {
      const bool hit = !slip || side * y < 0.35;
      rays.emplace_back((hit ? 1.0 : 2.0) * Vector2d(1.5, y), hit);  // else past where they stood
    }
    const auto c = StandAndSee(navigator, pose, rays, t);
    ASSERT_NE(c.kind, service::Navigator::Cycle::Kind::kBlocked) << c.reason;
    if (c.reason.find("the way around is") != std::string::npos) reason = c.reason;
    if (c.replanned && slip) ++slips;
    if (c.replanned && !slip && !reason.empty()) took_way_round_s = t;
  }
  EXPECT_GE(slips, 3) << "the replans never slipped past: the test tests nothing";
  ExpectWentRoundWhenDue(took_way_round_s, reason);
}

TEST(Navigator, TurnsRoundAPersonAtACornerWithoutTouchingThemInTheLasersGap) {
  // An L: a corridor east along the top, then south down the right, 3.5 m and 2.5 m wide; a
  // person standing near the inside of the corner (6 places), where the turn brings them into
  // the gap between the front and right lasers' fields (30-70 deg), the localized pose 0.06 m
  // off in a direction that changes with the place.
  nav::OccupancyGrid map = Room(160, 160, 0.05);
  for (int y = 0; y < 110; ++y)
    for (int x = 0; x < 90; ++x) map.At({x, y}) = nav::kOccupied;
  for (double px = 4.7; px < 5.6; px += 0.4) {
    for (double py = 5.7; py < 6.2; py += 0.4) {
      SCOPED_TRACE(::testing::Message() << "person at " << px << ", " << py);
      const auto person = OneWalker({Vector2d(px, py), Vector2d(px, py + 0.01)}, 1.0, 1e4);
      Drive drive(map, person, Vector3d(1.0, 6.5, 0.0), service::NavigatorOptions{});
      const double a = 7.0 * px + 3.0 * py;
      drive.pose_error = Vector3d(0.06 * std::cos(a), 0.06 * std::sin(a), 0.0);
      const auto cycles = drive.Run(Vector3d(6.0, 1.0, -M_PI / 2), 120.0);
      ASSERT_FALSE(cycles.empty());
      EXPECT_EQ(cycles.back().kind, service::Navigator::Cycle::Kind::kGoalReached)
          << cycles.back().reason;
      EXPECT_EQ(drive.pepper->CollisionCount(), 0);
    }
  }
}

TEST(Navigator, LooksAtTheWayAheadWhereAPersonMayStandUnseenInTheLasersGap) {
  // Willow's last-room doorway (holonav-bench-obstacles --gap-sweep, where two demo runs
  // touched a person): the robot comes west along the corridor and turns south past a door's
  // jamb; a person walks towards the jamb from the west at 1.03 m/s and stands 3.7 s beside it,
  // on the way round. With the start times below they walk into the gap between the front and
  // left lasers' fields while beyond the lasers' 3 m and are never seen before the robot is on
  // them: without unseen_path all three drives touch them (session 17).
  const auto willow =
      nav::LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml");
  ASSERT_TRUE(willow.ok()) << willow.error();
  for (const double start_s : {7.25, 7.5, 9.0}) {
    SCOPED_TRACE(::testing::Message() << "the person sets off at " << start_s << " s");
    auto person = OneWalker({Vector2d(20.83, 23.92), Vector2d(23.13, 22.93)}, 1.03, 3.7);
    person.walkers[0].start_s = start_s;
    Drive drive(*willow, person, Vector3d(27.5, 22.8, 2.78), service::NavigatorOptions{});
    drive.PeopleKeepClear();
    const auto cycles = drive.Run(Vector3d(25.0, 18.07, 0.0), 120.0);
    ASSERT_FALSE(cycles.empty());
    EXPECT_EQ(cycles.back().kind, service::Navigator::Cycle::Kind::kGoalReached)
        << cycles.back().reason;
    EXPECT_EQ(drive.pepper->CollisionCount(), 0);
  }
}

/// The remembered walls' returns within `radius` of `p`.
int RememberedNear(const service::Navigator& navigator, const Vector2d& p, double radius) {
  int n = 0;
  for (const Vector2d& q : navigator.RememberedWallReturns()) n += (q - p).norm() < radius;
  return n;
}

TEST(Navigator, ADwaThatOnlyCreepsClosesTheWayAfterStandingClosesAfterS) {
  // A DWA held to 1 cm/s and 0.03 rad/s (under what counts as moving: half of one control
  // period's acceleration, 1.5 cm/s and 0.0375 rad/s) in an empty room: its commands are
  // creeping, not going. After standing_closes_after_s (2 s) the way counts as closed at the
  // robot and the navigator waits, as when DWA finds no motion; before it, it creeps on.
  const nav::OccupancyGrid map = Room(120, 80, 0.05);
  Drive drive(map, {}, Vector3d(1.0, 2.0, 0.0), service::NavigatorOptions{});
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  nav::DwaOptions creeping;
  creeping.max_speed = 0.01;
  creeping.max_wz = 0.03;
  drive.navigator =
      std::make_unique<service::Navigator>(map, costmap, creeping, service::NavigatorOptions{});
  ASSERT_TRUE(drive.navigator->Start(drive.Pose().head<2>(), Vector3d(5.0, 2.0, 0.0)).ok());
  std::optional<double> waiting_from;
  while (drive.pepper->Now() < 6.0 && !waiting_from) {
    const double now = drive.pepper->Now();
    const auto c = drive.Cycle();
    if (c.waiting) {
      waiting_from = now;
      EXPECT_NE(c.reason.find("the way is closed at"), std::string::npos) << c.reason;
    } else {
      EXPECT_EQ(c.kind, service::Navigator::Cycle::Kind::kMove);
    }
  }
  ASSERT_TRUE(waiting_from.has_value()) << "crept on for 6 s";
  EXPECT_NEAR(*waiting_from, 2.0, 0.25);
}

TEST(Navigator, RemembersAPostItTurnedIntoTheLasersGap) {
  // A post (0.1 m square) 1 m ahead; the robot turns 0.9 rad to the left on the spot, which
  // puts the post in the gap between the front and right lasers' fields, and stands there 5 s
  // (a look lasts up to 3 s). DWA still keeps off where the lasers saw it (before session 17,
  // each frame's returns were kept 2 s).
  nav::OccupancyGrid map = Room(120, 80, 0.05);
  for (int y = 19; y <= 20; ++y)
    for (int x = 59; x <= 60; ++x) map.At({x, y}) = nav::kOccupied;  // (2.95-3.05, 0.95-1.05)
  const Vector2d post(3.0, 1.0);
  Drive drive(map, {}, Vector3d(2.0, 1.0, 0.0), service::NavigatorOptions{});
  while (drive.pepper->Now() < 1.0) drive.ScanAndMove(Vector3d::Zero());
  ASSERT_GT(RememberedNear(*drive.navigator, post, 0.1), 0);
  while (drive.pepper->Now() < 2.0) drive.ScanAndMove(Vector3d(0.0, 0.0, 0.9));
  while (drive.pepper->Now() < 7.0) drive.ScanAndMove(Vector3d::Zero());
  EXPECT_GT(RememberedNear(*drive.navigator, post, 0.1), 0);
  // Out of DWA's reach (1.3 m) they are dropped: 2.7 m on, away from it.
  while (drive.pepper->Now() < 16.0) drive.ScanAndMove(Vector3d(0.3, 0.0, 0.0));
  EXPECT_EQ(RememberedNear(*drive.navigator, post, 0.1), 0);
}

TEST(Navigator, ForgetsAPersonByAWallOnceALaserSeesThroughWhereTheyStood) {
  // A person standing with their back to the bottom wall (its face at y = 0.05; the person
  // 0.45 m across, 0.105-0.555), 1.1 m ahead of the robot and to its right: the part of their
  // side within the layer's static margin of the wall is taken for the wall's and remembered.
  // At 3 s they walk off along the wall, and the front laser sees past where they stood.
  const nav::OccupancyGrid map = Room(120, 80, 0.05);
  auto person = OneWalker({Vector2d(2.5, 0.33), Vector2d(5.5, 0.33)}, 1.0, 1e4);
  person.walkers[0].start_s = 3.0;
  Drive drive(map, person, Vector3d(1.5, 0.9, -0.6), service::NavigatorOptions{});
  // Remembered where they stood, more than 0.05 m off the wall's face.
  auto on_them = [&] {
    int n = 0;
    for (const Vector2d& q : drive.navigator->RememberedWallReturns())
      n += q.x() > 2.3 && q.x() < 2.7 && q.y() > 0.1 && q.y() < 0.3;
    return n;
  };
  while (drive.pepper->Now() < 2.9) drive.ScanAndMove(Vector3d::Zero());
  ASSERT_GT(on_them(), 0);
  while (drive.pepper->Now() < 5.0) drive.ScanAndMove(Vector3d::Zero());
  EXPECT_EQ(on_them(), 0);
}

/// A person the front laser sees 1 m ahead to the right, at (3.9, 4.55); the robot, at (3, 5)
/// facing +x, turns `turn_rad` to the left on the spot (1 s), which puts them in the gap
/// between the front and right lasers' fields, where they walk to `b` unseen; then it sets off
/// to `goal`. Returns how near (m) the base's edge came to the person.
double NearestToAPersonWhoWalkedInTheGap(const service::NavigatorOptions& options,
                                         const Vector2d& b, double turn_rad, const Vector2d& goal) {
  const nav::OccupancyGrid map = Room(200, 200, 0.05);
  sim::SiteObstaclesOptions person = OneWalker({Vector2d(3.9, 4.55), b}, 0.5, 1e4);
  person.walkers[0].start_s = 1.5;  // walks while the robot turns
  Drive drive(map, person, Vector3d(3.0, 5.0, 0.0), options);
  auto scan_and_turn = [&](double wz) { drive.ScanAndMove(Vector3d(0.0, 0.0, wz)); };
  while (drive.pepper->Now() < 1.0) scan_and_turn(0.0);       // sees them
  while (drive.pepper->Now() < 2.0) scan_and_turn(turn_rad);  // turns them into the gap
  while (drive.pepper->Now() < 3.0) scan_and_turn(0.0);
  EXPECT_TRUE(
      drive.navigator->Start(drive.Pose().head<2>(), Vector3d(goal.x(), goal.y(), 0.0)).ok());
  double nearest = INFINITY;
  for (int i = 0; i < 300; ++i) {
    const auto c = drive.Cycle();
    const Vector2d p = drive.Pose().head<2>();
    for (const sim::BoxObstacle& box : drive.obstacles.BoxesAt(drive.pepper->Now())) {
      const Vector2d q = p - box.centre;
      const double cs = std::cos(box.yaw_rad), sn = std::sin(box.yaw_rad);
      const Vector2d outside(std::abs(cs * q.x() + sn * q.y()) - 0.5 * box.length_m,
                             std::abs(-sn * q.x() + cs * q.y()) - 0.5 * box.width_m);
      nearest = std::min(nearest, outside.cwiseMax(0.0).norm() - 0.25);
    }
    if (c.kind == service::Navigator::Cycle::Kind::kGoalReached ||
        c.kind == service::Navigator::Cycle::Kind::kBlocked)
      break;
  }
  return nearest;
}

TEST(Navigator, KeepsOffWhereAPersonWalkedUnseenInTheLasersGap) {
  // The three nearest of 72 such cases (turns 0.4-0.8 rad, 8 directions of the 0.4 m walk,
  // 3 goals, session 11). Session 12: with none of blind_reach_m, follow_movers and
  // edge_extension_m the base's edge came within 0.052, 0.057 and 0.068 m of the person (the
  // walk towards the robot's side); with blind_reach_m alone 0.158, 0.127, 0.158 m; with all
  // three (the defaults) 0.161, 0.250, 0.158 m.
  struct Case {
    double turn_rad, walk_dir_rad;
    Vector2d goal;
  };
  for (const Case& k : {Case{0.4, 2.35, Vector2d(4.3, 3.6)}, Case{0.6, 0.0, Vector2d(5.0, 4.5)},
                        Case{0.6, 2.35, Vector2d(4.0, 3.0)}}) {
    SCOPED_TRACE(::testing::Message() << "turn " << k.turn_rad << ", walk " << k.walk_dir_rad);
    const Vector2d b =
        Vector2d(3.9, 4.55) + 0.4 * Vector2d(std::cos(k.walk_dir_rad), std::sin(k.walk_dir_rad));
    EXPECT_GE(NearestToAPersonWhoWalkedInTheGap({}, b, k.turn_rad, k.goal), 0.08);
  }
}

TEST(Navigator, ABoxAcrossTheOnlyDoorwayEndsTheGoalBlockedWithWhere) {
  const nav::OccupancyGrid map = TwoRooms(200, 120, 0.05, 20);
  sim::SiteObstaclesOptions boxes;
  boxes.boxes.push_back({Vector2d(5.3, 3.0), 0.5, 1.4, 0.0, 1.0});  // a trolley in the doorway
  service::NavigatorOptions options;
  options.blocked_wait_s = 8.0;
  Drive drive(map, boxes, Vector3d(2.0, 3.0, 0.0), options);
  const auto cycles = drive.Run(Vector3d(8.0, 3.0, 0.0), 120.0);
  ASSERT_FALSE(cycles.empty());
  const auto& last = cycles.back();
  ASSERT_EQ(last.kind, service::Navigator::Cycle::Kind::kBlocked) << last.reason;
  EXPECT_EQ(last.reason.rfind("blocked:", 0), 0u) << last.reason;
  // Where: a point of the old path at the doorway (x about 5 m).
  const auto open = last.reason.find("closed at (");
  ASSERT_NE(open, std::string::npos) << last.reason;
  const double x = std::stod(last.reason.substr(open + 11));
  EXPECT_NEAR(x, 5.0, 0.8) << last.reason;
  EXPECT_EQ(drive.pepper->CollisionCount(), 0);
  EXPECT_LT(drive.Pose().x(), 5.0);  // it did not get through
}

// A person walking to and fro across the only doorway for ~16 s and then away is no blockage:
// the wait counts from when they were last seen moving there (blocked_wait_s 12 s, longer than
// the marks' 10 s decay as in the default config, would have ended the goal while they paced;
// the box above still ends it).
TEST(Navigator, APersonPacingInTheDoorwayIsWaitedForNotCalledABlockage) {
  const nav::OccupancyGrid map = TwoRooms(200, 120, 0.05, 20);
  std::vector<Vector2d> pace;
  for (int k = 0; k < 8; ++k) pace.push_back(Vector2d(5.0, k % 2 == 0 ? 2.6 : 3.4));
  // Then into the far room's corner, out of the way, and stands there (a pause per waypoint:
  // 20 s) before pacing again.
  for (int k = 0; k < 20; ++k) pace.push_back(Vector2d(9.0, 5.3));
  sim::SiteObstaclesOptions people = OneWalker(pace, 0.6, 1.0);
  people.walkers[0].pause_s = 1.0;
  service::NavigatorOptions options;
  options.blocked_wait_s = 12.0;
  options.give_way_after_s = 0.0;  // the robot stays where it waits (the pacing is the test)
  Drive drive(map, people, Vector3d(2.0, 3.0, 0.0), options);
  const auto cycles = ThroughTheDoorway(drive);
  EXPECT_GT(WaitingCycles(cycles), 100) << "the robot should have waited for the person (> 10 s)";
  // Without the rule the same pacing ends the goal blocked.
  options.mover_blocked_wait_s = 0.0;
  Drive impatient(map, people, Vector3d(2.0, 3.0, 0.0), options);
  const auto ended = impatient.Run(Vector3d(8.0, 3.0, 0.0), 120.0);
  ASSERT_FALSE(ended.empty());
  EXPECT_EQ(ended.back().kind, service::Navigator::Cycle::Kind::kBlocked) << ended.back().reason;
}

// Giving way is backing at most give_way_m from where it began: a person who walks on towards
// where the robot backs (they keep 0.8 m from it, and step forward as it steps back) would
// herd it down the corridor. After the bound the robot holds; the person, waiting, gives way.
TEST(Navigator, GivingWayBacksAtMostGiveWayMetresWhenThePersonFollows) {
  const nav::OccupancyGrid map = Room(240, 30, 0.05);  // a 12 x 1.4 m corridor
  // From the far end towards the robot's start and on, slowly; stands at the near end.
  sim::SiteObstaclesOptions person = OneWalker({Vector2d(9.0, 0.7), Vector2d(0.8, 0.7)}, 0.3, 1e4);
  service::NavigatorOptions options;
  options.blocked_wait_s = 600.0;  // the test is the give-way, not the end of the wait
  Drive drive(map, person, Vector3d(5.0, 0.7, 0.0), options);
  drive.PeopleKeepClear();
  ASSERT_TRUE(drive.navigator->Start(drive.Pose().head<2>(), Vector3d(11.0, 0.7, 0.0)).ok());
  double began_x = NAN, min_x = INFINITY;
  while (drive.pepper->Now() < 60.0) {
    const auto c = drive.Cycle();
    if (c.kind == service::Navigator::Cycle::Kind::kGoalReached) break;
    if (std::isnan(began_x) && c.reason.rfind("waiting: giving way", 0) == 0)
      began_x = drive.Pose().x();
    if (!std::isnan(began_x)) min_x = std::min(min_x, drive.Pose().x());
  }
  ASSERT_FALSE(std::isnan(began_x)) << "the robot never gave way";
  EXPECT_GT(min_x, began_x - options.give_way_m - 0.1) << "herded from " << began_x;
  EXPECT_EQ(drive.pepper->CollisionCount(), 0);
}

/// The front laser's rays (robot frame): a person `ahead_m` in front (the middle ones), or
/// nothing (the whole field).
sdk::BaseScan FrontScan(std::optional<double> ahead_m) {
  sdk::BaseScan frame;
  const double half = ahead_m ? 0.2 : 0.5;
  for (double a = -half; a <= half + 1e-9; a += 0.05) {
    sdk::SensorRay ray;
    ray.origin = Vector2d(0.056, 0.0);
    ray.segment = 7;
    const double range = ahead_m ? *ahead_m / std::cos(a) : 3.0;
    ray.end = ray.origin + range * Vector2d(std::cos(a), std::sin(a));
    ray.hit = ahead_m.has_value();
    frame.rays.push_back(ray);
  }
  return frame;
}

/// The cycles of `seconds` of 0.1 s control cycles with the robot at `pose` (it does not move:
/// the test decides where it is), the front laser seeing FrontScan(ahead_m).
std::vector<service::Navigator::Cycle> StandAndStep(service::Navigator& navigator,
                                                    const Vector3d& pose,
                                                    std::optional<double> ahead_m, double& t,
                                                    double seconds) {
  std::vector<service::Navigator::Cycle> cycles;
  for (const double end = t + seconds; t < end; t += 0.1) {
    navigator.AddBaseScan(FrontScan(ahead_m), pose, Vector3d::Zero(), t);
    navigator.UpdateLayer(t);
    cycles.push_back(navigator.Step(pose, Vector3d::Zero(), t, 0.35));
  }
  return cycles;
}

TEST(Navigator, GivesWayTheWayItCameNotAlongTheOthersWay) {
  // Two 1.1 m corridors crossing at (3, 3) in a 6 x 6 m block. The robot came in from the west
  // and turned north at the crossing; a person stands 0.9 m north of it, in the way (no way
  // round). Straight away from them is south, along the way they walk if they are crossing
  // the robot's way (they follow it: herded, as in the demo); the way the robot came is west.
  nav::OccupancyGrid map = Room(120, 120, 0.05);
  for (int y = 1; y < 119; ++y) {
    for (int x = 1; x < 119; ++x) {
      const bool across = y >= 49 && y < 71, along = x >= 49 && x < 71;  // 2.45-3.55 m
      map.At({x, y}) = across || along ? nav::kFree : nav::kOccupied;
    }
  }
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  // The first give-way's velocity (map frame) of a robot that drove from `from` to `at` along a
  // straight line (none when `from` is `at`: it started there), turned to `at`'s yaw, with a
  // person 0.9 m in front of it, on its way to `goal`.
  auto first_give_way = [&](const Vector2d& from, const Vector3d& at, const Vector2d& goal) {
    service::Navigator navigator(map, costmap, {}, {});
    // Planned from the west corridor's middle line (a plan cannot start in inscribed cells).
    EXPECT_TRUE(
        navigator.Start(Vector2d(from.x(), 3.0), Vector3d(goal.x(), goal.y(), at.z())).ok());
    double t = 1.0;
    const Vector2d drive = at.head<2>() - from;
    for (double d = 0.0; d < drive.norm(); d += 0.05) {
      const Vector2d p = from + d * drive.normalized();
      StandAndStep(navigator, {p.x(), p.y(), std::atan2(drive.y(), drive.x())}, {}, t, 0.1);
    }
    for (const auto& c : StandAndStep(navigator, at, 0.9, t, 6.0)) {
      if (c.reason.rfind("waiting: giving way", 0) != 0) continue;
      EXPECT_EQ(c.kind, service::Navigator::Cycle::Kind::kMove);
      const double cz = std::cos(at.z()), sz = std::sin(at.z());  // robot frame to map frame
      return Vector2d(cz * c.command.vx - sz * c.command.vy, sz * c.command.vx + cz * c.command.vy);
    }
    ADD_FAILURE() << "the robot never gave way";
    return Vector2d(0.0, 0.0);
  };
  const Vector3d turned(3.0, 3.0, M_PI / 2);
  const Vector2d north(3.0, 5.5);
  const Vector2d along_the_trail = first_give_way(Vector2d(1.0, 3.0), turned, north);
  EXPECT_LT(along_the_trail.x(), -0.09) << along_the_trail.transpose();  // west, at 0.1 m/s
  EXPECT_NEAR(along_the_trail.y(), 0.0, 0.02) << along_the_trail.transpose();
  // Without a trail (it started there): straight away from the person.
  const Vector2d away = first_give_way(turned.head<2>(), turned, north);
  EXPECT_LT(away.y(), -0.09) << away.transpose();
  EXPECT_NEAR(away.x(), 0.0, 0.02) << away.transpose();
  // Along the west corridor 0.25 m from its south wall, inside the map's inscribed cells (DWA,
  // which keeps its own clearance, may take the robot there): it gives way all the same, along
  // the wall, not deeper in.
  {
    service::Navigator navigator(map, costmap, {}, {});
    const nav::Costmap& cost = navigator.CostmapInUse();
    ASSERT_GE(cost.StaticData()[cost.Index(*map.CellAt(1.5, 2.7))], nav::kInscribedCost);
  }
  const Vector2d beside_the_wall =
      first_give_way(Vector2d(0.5, 2.7), Vector3d(1.5, 2.7, 0.0), Vector2d(4.5, 3.0));
  EXPECT_LT(beside_the_wall.x(), -0.09) << beside_the_wall.transpose();
  EXPECT_GE(beside_the_wall.y(), -1e-3) << beside_the_wall.transpose();
}

// A replan runs on the planner's thread: the cycle that finds the way closed asks for it, the
// next takes it (a way round a person in an open room, weighed against waiting); when the way
// has opened by then, the plan is dropped and the robot goes on along the path it had.
TEST(Navigator, TakesAReplanInTheNextCycleAndDropsItWhenTheWayHasOpened) {
  const nav::OccupancyGrid map = Room(120, 80, 0.05);  // 6 x 4 m, open
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  const Vector3d pose(1.0, 2.0, 0.0);
  for (const bool opens : {false, true}) {
    service::Navigator navigator(map, costmap, {});
    ASSERT_TRUE(navigator.Start(pose.head<2>(), Vector3d(5.0, 2.0, 0.0)).ok());
    const std::vector<Vector2d> straight = navigator.Path();
    double t = 1.0;
    const auto asked = StandAndStep(navigator, pose, 1.2, t, 0.1).back();
    EXPECT_TRUE(asked.waiting) << asked.reason;
    EXPECT_FALSE(asked.replanned);
    EXPECT_EQ(navigator.Replans(), 0) << "asked for, not taken yet";
    // The person steps aside (the lasers see through where they stood), or stays.
    const auto taken =
        StandAndStep(navigator, pose, opens ? std::nullopt : std::optional<double>(1.2), t, 0.1)
            .back();
    EXPECT_EQ(navigator.Replans(), 1) << "taken in the next cycle";
    if (opens) {
      EXPECT_FALSE(taken.replanned) << taken.reason;
      EXPECT_EQ(navigator.Path(), straight) << "the plan round the person was dropped";
      EXPECT_EQ(taken.kind, service::Navigator::Cycle::Kind::kMove) << taken.reason;
    } else {  // weighed: the way round is longer, and is waited for as long as it adds
      EXPECT_NE(taken.reason.find("the way around is"), std::string::npos) << taken.reason;
      EXPECT_EQ(navigator.Path(), straight);
    }
  }
}

// At one place the robot gives way once in give_way_again_after_s: when the way opens and the
// same person closes it again there, it is their turn (both stepping back at once, and both
// coming back, made a dance at one crossing in the demo), for give_way_turn_s. Elsewhere it
// gives way again.
TEST(Navigator, GivesWayAtOnePlaceOnceThenItIsTheOthersTurn) {
  const nav::OccupancyGrid map = Room(200, 24, 0.05);  // a 10 x 1.1 m corridor: no way round
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  // The reasons over `seconds` of 0.1 s cycles with the robot standing at `pose`.
  auto run = [&](service::Navigator& navigator, const Vector3d& pose, std::optional<double> ahead,
                 double& t, double seconds) {
    std::vector<std::string> reasons;
    for (const auto& c : StandAndStep(navigator, pose, ahead, t, seconds))
      reasons.push_back(c.reason);
    return reasons;
  };
  auto gave_way = [](const std::vector<std::string>& reasons) {
    return std::any_of(reasons.begin(), reasons.end(),
                       [](const std::string& r) { return r.rfind("waiting: giving way", 0) == 0; });
  };
  for (const double again_after_s : {60.0, 0.0}) {
    service::NavigatorOptions options;
    options.give_way_again_after_s = again_after_s;
    service::Navigator navigator(map, costmap, {}, options);
    const Vector3d pose(3.0, 0.6, 0.0);
    ASSERT_TRUE(navigator.Start(pose.head<2>(), Vector3d(9.0, 0.6, 0.0)).ok());
    double t = 1.0;
    EXPECT_TRUE(gave_way(run(navigator, pose, 0.9, t, 5.0)));      // waited 3 s: gives way
    const auto open = run(navigator, pose, std::nullopt, t, 2.0);  // they stepped back
    EXPECT_EQ(open.back(), "") << open.back();                     // on again
    const auto again = run(navigator, pose, 0.9, t, 6.0);          // and came back
    EXPECT_EQ(gave_way(again), again_after_s == 0.0) << again.back();
    EXPECT_EQ(again.back().rfind("waiting:", 0), 0u) << again.back();
    // Still there once the robot has waited give_way_turn_s (9 s): they did not take their
    // turn (a person who cannot step back): it gives way again.
    EXPECT_TRUE(gave_way(run(navigator, pose, 0.9, t, 4.0))) << "again_after_s " << again_after_s;
    // Elsewhere (2 m on) it gives way again.
    const Vector3d on(5.0, 0.6, 0.0);
    run(navigator, on, std::nullopt, t, 2.0);
    EXPECT_TRUE(gave_way(run(navigator, on, 0.9, t, 5.0))) << "again_after_s " << again_after_s;
  }
}

TEST(Navigator, AWayThatOpensForAMomentDoesNotRestartTheWaitToGiveWay) {
  // A person stands 0.9 m ahead in a corridor with no way round and shifts on their feet: the
  // lasers see past them for one frame in 2 s. The robot stands (the test holds it where it
  // is), so it has not got on: it gives way give_way_after_s after the way closed, and, back at
  // the same place, give_way_turn_s after it stopped backing (counted from the last moment
  // the way was open, it would never give way).
  const nav::OccupancyGrid map = Room(200, 24, 0.05);  // 10 x 1.1 m
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  const service::NavigatorOptions options;
  service::Navigator navigator(map, costmap, {}, options);
  const Vector3d pose(3.0, 0.6, 0.0);
  ASSERT_TRUE(navigator.Start(pose.head<2>(), Vector3d(9.0, 0.6, 0.0)).ok());
  std::vector<double> starts, ends;  // of the give-ways (runs of giving-way cycles)
  bool before = false;
  double t = 1.0;
  while (t < 31.0) {
    const double at = t;
    const bool open = std::fmod(at - 1.0, 2.0) > 1.85;
    const auto c = StandAndStep(navigator, pose, open ? std::nullopt : std::optional(0.9), t, 0.1);
    ASSERT_EQ(c.size(), 1u);
    ASSERT_NE(c[0].kind, service::Navigator::Cycle::Kind::kBlocked) << c[0].reason;
    const bool giving = c[0].reason.rfind("waiting: giving way", 0) == 0;
    if (giving && !before) starts.push_back(at);
    if (giving && ends.size() < starts.size()) ends.push_back(at);
    if (giving) ends.back() = at;
    before = giving;
  }
  ASSERT_GE(starts.size(), 2u) << "gave way " << starts.size() << " times in 30 s";
  EXPECT_NEAR(starts[0], 1.0 + options.give_way_after_s, 0.25);
  EXPECT_GE(starts[1] - ends[0], options.give_way_turn_s);
  EXPECT_LE(starts[1] - ends[0], options.give_way_turn_s + 0.5);
}

TEST(Navigator, TheMeshMarksATableTheLasersPassUnderButNotTheMapsWalls) {
  const nav::OccupancyGrid map = Room(100, 100, 0.05);
  service::NavigatorOptions options;
  options.surface_radius_m = 3.0;
  service::Navigator navigator(map, {}, {}, options);
  // The world frame is the map's turned by 90 deg and shifted; the floor is z = 0.
  Eigen::Isometry3d map_T_world = Eigen::Isometry3d::Identity();
  map_T_world.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  map_T_world.translation() = Eigen::Vector3d(1.0, 0.5, 0.0);
  const Eigen::Isometry3d world_T_map = map_T_world.inverse(Eigen::Isometry);
  geometry::TriangleMesh mesh;
  sim::AppendBoxMesh({Vector2d(3.0, 2.5), 0.8, 0.6, 0.0, 0.75}, world_T_map, mesh);   // a table
  sim::AppendBoxMesh({Vector2d(2.5, 0.03), 5.0, 0.06, 0.0, 2.5}, world_T_map, mesh);  // the wall
  navigator.AddMesh(mesh, map_T_world, Eigen::Vector4d(0, 0, 1, 0), Vector2d(2.0, 2.5), 1.0);
  navigator.UpdateLayer(1.0);
  const auto cells = navigator.ObstacleCells();
  ASSERT_FALSE(cells.empty());
  for (const Vector2d& c : cells) {
    EXPECT_LT(std::abs(c.x() - 3.0), 0.45 + 0.05) << c.transpose();  // the table's outline
    EXPECT_LT(std::abs(c.y() - 2.5), 0.35 + 0.05) << c.transpose();
  }
  // The default: the mesh is not a source.
  service::Navigator off(map, {}, {});
  off.AddMesh(mesh, map_T_world, Eigen::Vector4d(0, 0, 1, 0), Vector2d(2.0, 2.5), 1.0);
  off.UpdateLayer(1.0);
  EXPECT_TRUE(off.ObstacleCells().empty());
}

TEST(Navigator, BacksAwayFromAPersonWhoSteppedUpToTheRobot) {
  const nav::OccupancyGrid map = Room(100, 100, 0.05);
  nav::CostmapOptions costmap;
  costmap.inscribed_radius_m = 0.35;
  service::Navigator navigator(map, costmap, {});
  const Vector3d pose(2.0, 2.5, 0.0);  // facing +x
  ASSERT_TRUE(navigator.Start(pose.head<2>(), Vector3d(4.0, 2.5, 0.0)).ok());
  // A person 0.3 m ahead: the robot's own cell is now within the inscribed radius.
  sdk::BaseScan scan;
  for (double y = -0.1; y <= 0.1 + 1e-9; y += 0.05) {
    sdk::SensorRay ray;
    ray.origin = Vector2d(0.056, 0.0);
    ray.end = Vector2d(0.3, y);
    ray.hit = true;
    scan.rays.push_back(ray);
  }
  navigator.AddBaseScan(scan, pose, Vector3d::Zero(), 1.0);
  navigator.UpdateLayer(1.0);
  // The first cycle asks for a plan (on the planner's thread), the next takes it: the start is
  // occupied, and the robot backs away.
  const auto asked = navigator.Step(pose, Vector3d::Zero(), 1.0, 0.35);
  EXPECT_EQ(asked.kind, service::Navigator::Cycle::Kind::kWait) << asked.reason;
  EXPECT_EQ(navigator.Replans(), 0);
  const auto cycle = navigator.Step(pose, Vector3d::Zero(), 1.1, 0.35);
  EXPECT_EQ(navigator.Replans(), 1);
  ASSERT_EQ(cycle.kind, service::Navigator::Cycle::Kind::kMove) << cycle.reason;
  EXPECT_NE(cycle.reason.find("backing away"), std::string::npos) << cycle.reason;
  EXPECT_LT(cycle.command.vx, -0.05);  // backwards, away from them
  EXPECT_LT(std::abs(cycle.command.vy), 0.03);
  EXPECT_LE(std::hypot(cycle.command.vx, cycle.command.vy), 0.1 + 1e-9);

  // With the room's wall right behind the robot, straight back is not free: it backs away to
  // the side.
  service::Navigator cornered(map, costmap, {});
  const Vector3d at_wall(0.47, 2.5, 0.0);
  ASSERT_TRUE(cornered.Start(at_wall.head<2>(), Vector3d(4.0, 2.5, 0.0)).ok());
  cornered.AddBaseScan(scan, at_wall, Vector3d::Zero(), 1.0);
  cornered.UpdateLayer(1.0);
  cornered.Step(at_wall, Vector3d::Zero(), 1.0, 0.35);
  const auto side = cornered.Step(at_wall, Vector3d::Zero(), 1.1, 0.35);
  ASSERT_EQ(side.kind, service::Navigator::Cycle::Kind::kMove) << side.reason;
  EXPECT_NE(side.reason.find("backing away"), std::string::npos) << side.reason;
  EXPECT_GT(std::abs(side.command.vy), 0.05);
  EXPECT_LT(side.command.vx, 0.02);  // sideways (within 0.2 rad), not towards the person
}

}  // namespace
}  // namespace holonav
