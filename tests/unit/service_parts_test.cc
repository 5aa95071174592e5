// The service's three parts on their own (service/calibration_job.h, anchor_keeper.h,
// navigator.h): each does its job without the state machine around it.
#include <gtest/gtest.h>

#include <fstream>

#include "common/atomic_file.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "sdk/sim/sim_world.h"
#include "sdk/sim/spatial_mesh.h"
#include "service/anchor_keeper.h"
#include "service/calibration_job.h"
#include "service/navigator.h"
#include "test_dir.h"

namespace holonav::service {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

nav::OccupancyGrid Willow() {
  auto grid =
      nav::LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml");
  EXPECT_TRUE(grid.ok()) << grid.error();
  return *grid;
}

std::pair<double, double> MountError(const Isometry3d& a, const Isometry3d& b) {
  const Isometry3d e = a.inverse(Eigen::Isometry) * b;
  return {e.translation().norm(), geometry::ToRotationVector(geometry::RotationOf(e)).norm()};
}

TEST(CalibrationJob, RunsTheMotionsSolvesAndSavesWhatLoadReadsBack) {
  const std::string path = holonav::testing::FreshTestDir() + "/calibration.json";
  EXPECT_FALSE(CalibrationJob::Load(path)->has_value()) << "no file: not calibrated";
  sim::SimWorldOptions options;
  options.SetSeed(7);
  sim::SimWorld world(options);
  CalibrationJob job(world.pepper, world.clock, world.feed, {}, {}, path);
  std::vector<double> fractions;
  auto done = job.Run(
      CalibrationJob::Method::kTwoRotation,
      [&](const behavior::Progress& p) { fractions.push_back(p.fraction); }, [] { return false; });
  ASSERT_TRUE(done.ok()) << done.error();
  const auto [t, r] = MountError(done->head_T_device, options.hololens.head_T_device);
  EXPECT_LT(t, 0.005);
  EXPECT_LT(r, 0.005);
  EXPECT_EQ(done->summary.method, "two-rotation");
  EXPECT_EQ(fractions.back(), 1.0);
  auto loaded = CalibrationJob::Load(path);
  ASSERT_TRUE(loaded.ok() && loaded->has_value()) << loaded.error();
  EXPECT_LT(MountError((*loaded)->head_T_device, done->head_T_device).first, 1e-9);
}

TEST(CalibrationJob, ACancelStopsTheRobotAndLeavesTheFileAsItWas) {
  const std::string path = holonav::testing::FreshTestDir() + "/calibration.json";
  ASSERT_TRUE(common::WriteFileAtomically(path, "{\"broken\": true}\n").ok);
  auto broken = CalibrationJob::Load(path);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().find(path), std::string::npos) << broken.error();
  sim::SimWorld world(sim::SimWorldOptions{});
  CalibrationJob job(world.pepper, world.clock, world.feed, {}, {}, path);
  int steps = 0;
  auto done = job.Run(
      CalibrationJob::Method::kTwoRotation, [&](const behavior::Progress&) { ++steps; },
      [&] { return steps >= 2; });
  ASSERT_FALSE(done.ok());
  EXPECT_EQ(done.error(), "cancelled");
  std::ifstream in(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{\"broken\": true}\n");
  EXPECT_LT(Vector3d(world.pepper.getRobotVelocity().data()).norm(), 1e-9) << "the base is still";
  EXPECT_FALSE(CalibrationJob::MethodFromName("spin").has_value());
}

TEST(AnchorKeeper, AlignsFromAGuessAboutTheRobotAndReanchorsOnlyWhenFar) {
  const nav::OccupancyGrid map = Willow();
  AnchorKeeper keeper(map, AnchorKeeperOptions{});
  EXPECT_FALSE(keeper.Aligned());
  EXPECT_TRUE(keeper.MapTWorld(0.0).isApprox(Isometry3d::Identity()));
  // The world frame: map_T_world = (10, -5, 0.4), 1.2 m above the floor.
  Isometry3d map_T_world = geometry::FromPlanar(10.0, -5.0, 0.4);
  map_T_world.translation().z() = 1.2;
  const geometry::TriangleMesh mesh =
      sim::MakeSpatialMesh(map, map_T_world.inverse(Eigen::Isometry), {});
  const Eigen::Vector4d floor(0.0, 0.0, 1.0, 1.2);
  // The robot stands at (40, 45, -2) on the map; its foot in the world frame follows.
  const Isometry3d map_T_foot = geometry::FromPlanar(40.0, 45.0, -2.0);
  const Isometry3d world_T_foot = map_T_world.inverse(Eigen::Isometry) * map_T_foot;
  const Vector2d device = world_T_foot.translation().head<2>();
  // A guess right at the robot but 15 degrees off, as dragging the robot on the page gives.
  auto aligned = keeper.Align(mesh, floor, world_T_foot, 40.1, 44.9, -2.0 + 0.26, device, 3.0);
  ASSERT_TRUE(aligned.ok()) << aligned.error();
  EXPECT_TRUE(keeper.Aligned());
  const Vector3d found = geometry::ToPlanar(keeper.MapTWorld(3.0));
  EXPECT_LT((found.head<2>() - Vector2d(10.0, -5.0)).norm(), 0.05) << found.transpose();
  EXPECT_NEAR(found.z(), 0.4, 0.01);
  EXPECT_LT((keeper.AnchorInWorld() - device).norm(), 1e-12);
  EXPECT_FALSE(keeper.ReanchorDue(device + Vector2d(1.0, 0.0)));
  EXPECT_TRUE(keeper.ReanchorDue(device + Vector2d(5.0, 0.0)));
  // A guess in another part of the building is refused, and the alignment in force stays.
  auto refused = keeper.Align(mesh, floor, world_T_foot, 12.0, 12.0, 1.0, device, 4.0);
  EXPECT_FALSE(refused.ok());
  EXPECT_LT((geometry::ToPlanar(keeper.MapTWorld(4.0)) - found).norm(), 1e-9);
  EXPECT_GT(keeper.RenderWalls(mesh, floor, 500).size(), 400u);
}

TEST(Navigator, PlansDrivesToTheGoalAndRefusesWhatItCannotReach) {
  const nav::OccupancyGrid map = Willow();
  nav::DwaOptions dwa;
  Navigator navigator(map, {}, dwa);
  EXPECT_FALSE(navigator.CheckGoal(1e6, 0.0).ok);
  EXPECT_NE(navigator.CheckGoal(3.0, 50.0).message.find("obstacle"), std::string::npos);
  EXPECT_FALSE(navigator.CheckGoal(NAN, 1.0).ok);
  ASSERT_TRUE(navigator.CheckGoal(33.0, 29.0).ok);
  auto plan = navigator.Start(Vector2d(40.0, 45.0), Vector3d(33.0, 29.0, 1.0));
  ASSERT_TRUE(plan.ok()) << plan.error();
  EXPECT_EQ(navigator.Path().size(), plan->path.size());
  // A holonomic base that does what it is told, one control period at a time.
  Vector3d pose(40.0, 45.0, -2.0), velocity = Vector3d::Zero();
  Navigator::Cycle cycle;
  for (int i = 0; i < 600; ++i) {
    cycle = navigator.Step(pose, velocity, i * dwa.control_period_s, dwa.max_speed);
    if (cycle.kind == Navigator::Cycle::Kind::kGoalReached) break;
    velocity = cycle.kind == Navigator::Cycle::Kind::kMove
                   ? Vector3d(cycle.command.vx, cycle.command.vy, cycle.command.wz)
                   : Vector3d::Zero();
    const double dt = dwa.control_period_s, c = std::cos(pose.z()), s = std::sin(pose.z());
    pose += dt * Vector3d(c * velocity.x() - s * velocity.y(), s * velocity.x() + c * velocity.y(),
                          velocity.z());
    const auto cell = map.CellAt(pose.x(), pose.y());
    ASSERT_TRUE(cell && navigator.CostmapInUse().Traversable(*cell))
        << "hit at " << pose.transpose();
  }
  ASSERT_EQ(cycle.kind, Navigator::Cycle::Kind::kGoalReached) << cycle.reason;
  EXPECT_LT((pose.head<2>() - Vector2d(33.0, 29.0)).norm(), dwa.goal_tolerance_m + 0.01);
  // A goal in a closed-off part of the map: no path, with the planner's reason.
  auto none = navigator.Start(Vector2d(40.0, 45.0), Vector3d(0.5, 0.5, 0.0));
  EXPECT_FALSE(none.ok());
}

}  // namespace
}  // namespace holonav::service
