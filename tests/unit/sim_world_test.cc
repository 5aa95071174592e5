// The simulated world end to end: calibration motions produce logs that satisfy AX = XB with
// the true mount (method.md eq. 7-9, 11); the spatial mesh; scenario files.
#include "sdk/sim/sim_world.h"

#include <gtest/gtest.h>

#include "behavior/calibration_motions.h"
#include "geometry/rigid_transform.h"
#include "io/calibration_log_json.h"
#include "map/map_io.h"
#include "sdk/sim/scenario.h"

namespace holonav::sim {
namespace {

using calibration::TransitionKind;
using Eigen::Isometry3d;
using Eigen::Vector3d;

SimWorldOptions Seeded(std::uint64_t seed) {
  SimWorldOptions options;
  options.SetSeed(seed);
  return options;
}

/// The AX = XB error of one transition with the true X: (rotation rad, translation m).
std::pair<double, double> AxxbError(const calibration::Station& s1, const calibration::Station& s2,
                                    const Isometry3d& X) {
  const Isometry3d A = s1.odom_T_head.inverse(Eigen::Isometry) * s2.odom_T_head;
  const Isometry3d B = s1.world_T_device.inverse(Eigen::Isometry) * s2.world_T_device;
  const Isometry3d E = (A * X).inverse(Eigen::Isometry) * (X * B);
  return {geometry::ToRotationVector(geometry::RotationOf(E)).norm(), E.translation().norm()};
}

TEST(CalibrationMotions, TwoRotationLogSatisfiesAxxbWithTheTrueMount) {
  SimWorld world(Seeded(11));
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
  std::vector<double> fractions;
  auto log = motions.RunTwoRotation(
      [&](const behavior::Progress& p) { fractions.push_back(p.fraction); }, nullptr);
  ASSERT_TRUE(log.ok()) << log.error();
  ASSERT_EQ(log->stations.size(), 6u);
  ASSERT_EQ(log->transitions.size(), 4u);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_EQ(fractions.back(), 1.0);
  const Isometry3d X = world.hololens.Options().head_T_device;
  for (const auto& t : log->transitions) {
    EXPECT_EQ(t.kind, TransitionKind::kRotation);
    const Isometry3d A = log->stations[t.from].odom_T_head.inverse(Eigen::Isometry) *
                         log->stations[t.to].odom_T_head;
    EXPECT_GT(geometry::ToRotationVector(geometry::RotationOf(A)).norm(), 0.3);
    const auto [rotation, translation] = AxxbError(log->stations[t.from], log->stations[t.to], X);
    EXPECT_LT(rotation, 0.002) << t.from << "->" << t.to;  // station noise: ~0.3 mrad
    EXPECT_LT(translation, 0.004) << t.from << "->"
                                  << t.to;  // and drift of ~1 % of the head's travel
  }
}

// The head moves are sampled and the encoders' lag behind the device measured from them, over
// seeds and lags the simulation is set to: within 4 sigma of the truth, sigma under 10 ms (the
// config's prior is 60 +- 40 ms), and the log's JSON carries it.
TEST(CalibrationMotions, TheHeadMovesMeasureTheEncoderLag) {
  for (const auto& [seed, lag] :
       {std::pair{21, 0.040}, std::pair{22, 0.060}, std::pair{23, 0.090}}) {
    SimWorldOptions options = Seeded(seed);
    options.pepper.encoder_lag_s = lag;
    SimWorld world(options);
    behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
    auto log = motions.RunTwoRotation(nullptr, nullptr);
    ASSERT_TRUE(log.ok()) << log.error();
    ASSERT_TRUE(log->encoder_lag.has_value()) << "seed " << seed;
    EXPECT_GT(log->encoder_lag->windows, 0u);
    EXPECT_LT(log->encoder_lag->sigma_s, 0.010);
    EXPECT_NEAR(log->encoder_lag->lag_s, lag, 4.0 * log->encoder_lag->sigma_s) << "seed " << seed;
    const nlohmann::json j = io::CalibrationLogToJson(*log);
    auto back = io::CalibrationLogFromJson(j);
    ASSERT_TRUE(back.ok()) << back.error();
    ASSERT_TRUE(back->encoder_lag.has_value());
    EXPECT_DOUBLE_EQ(back->encoder_lag->lag_s, log->encoder_lag->lag_s);
  }
}

TEST(CalibrationMotions, HorizontalLogHasSpinsDrivesAndFloorSamples) {
  SimWorld world(Seeded(12));
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
  auto log = motions.RunHorizontal(nullptr, nullptr);
  ASSERT_TRUE(log.ok()) << log.error();
  ASSERT_EQ(log->stations.size(), 5u);
  const Isometry3d X = world.hololens.Options().head_T_device;
  for (const auto& s : log->stations) {
    ASSERT_TRUE(s.floor.has_value());
    // Eq. (11): n_head . (t_X - p_foot_head) = h, within the app's plane error (3 mm sigma,
    // which a station does not average down: 4 sigma).
    const Vector3d n_head = X.rotation() * s.floor->normal_in_device;
    EXPECT_NEAR(n_head.dot(X.translation() - s.head_T_foot.translation()), s.floor->height_m,
                0.012);
  }
  EXPECT_EQ(log->transitions[0].kind, TransitionKind::kRotation);
  EXPECT_EQ(log->transitions[3].kind, TransitionKind::kTranslation);
  const Isometry3d A =
      log->stations[2].odom_T_head.inverse(Eigen::Isometry) * log->stations[3].odom_T_head;
  EXPECT_NEAR(A.translation().norm(), 0.5, 0.01);
  for (const auto& t : log->transitions) {
    const auto [rotation, translation] = AxxbError(log->stations[t.from], log->stations[t.to], X);
    EXPECT_LT(rotation, 0.05);  // odometry slip: 2 % of a 1.5 rad spin
    EXPECT_LT(translation, 0.03);
  }
}

TEST(CalibrationMotions, CancelStopsAndReports) {
  SimWorld world(Seeded(13));
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
  int progress_calls = 0;
  auto cancelled = [&] { return progress_calls >= 3; };  // during the first spin
  world.pepper.SetInterruptCheck(cancelled);  // what the service's cancel does on the sim
  auto log = motions.RunHorizontal([&](const behavior::Progress&) { ++progress_calls; }, cancelled);
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.error(), "cancelled");
  EXPECT_EQ(log.error(), "cancelled");
  // The base brakes at its acceleration limit and is still within a second.
  world.pepper.SetInterruptCheck(nullptr);
  world.pepper.Advance(1.5);
  EXPECT_FALSE(world.pepper.moveIsActive());
  EXPECT_EQ(world.pepper.getRobotVelocity(), std::vector<double>({0.0, 0.0, 0.0}));
}

TEST(CalibrationMotions, NoDeviceDataIsAClearError) {
  SimWorldOptions options = Seeded(14);
  options.hololens.losses = {{0.0, 1000.0}};
  SimWorld world(options);
  behavior::CalibrationMotionOptions motion_options;
  motion_options.settle_timeout_s = 1.0;
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, motion_options);
  auto log = motions.RunTwoRotation(nullptr, nullptr);
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.error().find("no tracked HoloLens poses"), std::string::npos) << log.error();
}

TEST(SpatialMesh, WallsOfTheWillowMapInTheWorldFrame) {
  auto grid =
      nav::LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml");
  ASSERT_TRUE(grid.ok()) << grid.error();
  SpatialMeshOptions options;
  options.floor_patch_m = 0.0;
  options.hole_fraction = 0.0;
  options.vertex_noise_m = 0.0;
  const Isometry3d map_T_world =
      geometry::FromPlanar(3.0, 4.0, 0.5) * geometry::Translation(0, 0, 1.2);
  const auto full = MakeSpatialMesh(*grid, map_T_world.inverse(Eigen::Isometry), options);
  ASSERT_GT(full.triangles.size(), 1000u);
  for (const Vector3d& v_world : full.vertices) {
    const Vector3d v_map = map_T_world * v_world;
    EXPECT_TRUE(std::abs(v_map.z()) < 1e-9 || std::abs(v_map.z() - 2.5) < 1e-9);
  }
  // Every wall quad lies on a cell edge between a free and a non-free cell: its midpoint,
  // nudged to either side along the wall's normal, lands in one free and one non-free cell.
  for (std::size_t t = 0; t < full.triangles.size(); t += 2) {
    const Vector3d a = map_T_world * full.vertices[full.triangles[t][0]];
    const Vector3d b = map_T_world * full.vertices[full.triangles[t][1]];
    const Eigen::Vector2d mid = 0.5 * (a + b).head<2>();
    const Eigen::Vector2d along = (b - a).head<2>().normalized();
    const Eigen::Vector2d normal(-along.y(), along.x());
    auto free_at = [&](const Eigen::Vector2d& p) {
      const auto c = grid->CellAt(p.x(), p.y());
      return c && grid->At(*c) == nav::kFree;
    };
    ASSERT_NE(free_at(mid + 0.01 * normal), free_at(mid - 0.01 * normal)) << t;
  }

  options.hole_fraction = 0.2;
  const auto holed = MakeSpatialMesh(*grid, map_T_world.inverse(Eigen::Isometry), options);
  EXPECT_NEAR(static_cast<double>(holed.triangles.size()) / full.triangles.size(), 0.8, 0.01);
  options.vertex_noise_m = 0.01;
  options.floor_patch_m = 1.0;
  const auto a = MakeSpatialMesh(*grid, map_T_world.inverse(Eigen::Isometry), options);
  const auto b = MakeSpatialMesh(*grid, map_T_world.inverse(Eigen::Isometry), options);
  EXPECT_EQ(a.vertices, b.vertices);                      // deterministic for a seed
  EXPECT_GT(a.triangles.size(), holed.triangles.size());  // plus the floor
}

TEST(Scenario, OverridesDefaultsAndRejectsUnknownKeys) {
  SimWorldOptions options;
  ASSERT_TRUE(ApplyScenario(nlohmann::json::parse(R"({"pepper": {"encoder_lag_s": 0.08},
      "hololens": {"latency_s": 0.05, "map_T_world": [1, 2, 0.5], "losses": [[1, 2]],
                   "jumps": [[3, 0.1, 0, 0]]}})"),
                            options)
                  .ok);
  EXPECT_EQ(options.pepper.encoder_lag_s, 0.08);
  EXPECT_EQ(options.hololens.latency_s, 0.05);
  EXPECT_EQ(options.hololens.map_T_world_planar, Vector3d(1, 2, 0.5));
  ASSERT_EQ(options.hololens.losses.size(), 1u);
  EXPECT_EQ(options.pepper.encoder_noise_rad, 0.002);  // untouched default
  const Status typo =
      ApplyScenario(nlohmann::json::parse(R"({"pepper": {"encoder_lagg": 1}})"), options);
  EXPECT_FALSE(typo.ok);
  EXPECT_NE(typo.message.find("pepper.encoder_lagg: unknown key"), std::string::npos);
  const Status range =
      ApplyScenario(nlohmann::json::parse(R"({"pepper": {"encoder_lag_s": 5}})"), options);
  EXPECT_NE(range.message.find("encoder_lag_s"), std::string::npos);
  EXPECT_FALSE(
      ApplyScenario(nlohmann::json::parse(R"({"pepper": {"encoder_lag_s": "x"}})"), options).ok);
  EXPECT_FALSE(ApplyScenario(nlohmann::json::parse(R"({"robot": {}})"), options).ok);
  EXPECT_NE(ApplyScenarioFile("/nonexistent/scenario.json", options).message.find("cannot open"),
            std::string::npos);
}

}  // namespace
}  // namespace holonav::sim
