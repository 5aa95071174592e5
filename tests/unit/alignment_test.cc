// Anchor alignment and map capture (method.md §4) on the simulated HoloLens mesh.
#include "alignment/alignment.h"

#include <gtest/gtest.h>

#include "alignment/map_capture.h"
#include "alignment/reanchoring.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "sdk/sim/spatial_mesh.h"
#include "test_dir.h"

namespace holonav::nav {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

OccupancyGrid Willow() {
  auto grid =
      LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml");
  EXPECT_TRUE(grid.ok()) << grid.error();
  return *grid;
}

/// The simulated mesh of `map` seen from a world frame placed at map_T_world (planar) 1.2 m
/// above the floor.
geometry::TriangleMesh MeshOf(const OccupancyGrid& map, const Vector3d& map_T_world_planar,
                              std::uint64_t seed = 1) {
  Isometry3d map_T_world =
      geometry::FromPlanar(map_T_world_planar.x(), map_T_world_planar.y(), map_T_world_planar.z());
  map_T_world.translation().z() = 1.2;
  sim::SpatialMeshOptions options;
  options.seed = seed;
  return sim::MakeSpatialMesh(map, map_T_world.inverse(Eigen::Isometry), options);
}

const Eigen::Vector4d kFloor(0.0, 0.0, 1.0, 1.2);  // z = -1.2 in the world frame

TEST(Alignment, AMeshMadeFromTheMapAlignsBackToTheIdentity) {
  const OccupancyGrid map = Willow();
  const ChamferField field(map);
  const AlignmentResult r = Align(MeshOf(map, Vector3d::Zero()), kFloor, field, {0.6, -0.5, 0.25});
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_LT(std::hypot(r.x, r.y), 0.02);
  EXPECT_LT(std::abs(r.yaw), 0.3 * M_PI / 180.0);
  EXPECT_NEAR(r.map_T_world.translation().z(), 1.2, 1e-12);  // from the floor plane
  EXPECT_GT(r.inlier_ratio, 0.8);
  EXPECT_LT(r.residual_rms_m, 0.03);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(r.stddev[i], 0.0);
    EXPECT_LT(r.stddev[i], 0.01);
  }
}

TEST(Alignment, RecoversARandomPlacementFromARoughGuess) {
  const OccupancyGrid map = Willow();
  const ChamferField field(map);
  const Vector3d truth(3.0, -2.0, 2.1);
  const AlignmentResult r =
      Align(MeshOf(map, truth, 5), kFloor, field, truth + Vector3d(-0.7, 0.6, -0.3));
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_LT(std::hypot(r.x - truth.x(), r.y - truth.y()), 0.05);
  EXPECT_LT(std::abs(std::remainder(r.yaw - truth.z(), 2 * M_PI)), 0.5 * M_PI / 180.0);
}

TEST(Reanchoring, ACorrectionTheDriftCannotExplainIsRefused) {
  // The device 2.6 m from its anchor in willow's corridor, the alignment in use `offset` off the
  // mesh's truth. A drift-sized correction (0.08 m) is taken; 0.3 m, which drift over 2.6 m
  // cannot explain (what a wrong match among people looks like), is refused with the reason.
  const OccupancyGrid map = Willow();
  const ChamferField field(map);
  const Vector3d truth(3.0, -2.0, 2.1);  // map_T_world, planar
  const geometry::TriangleMesh mesh = MeshOf(map, truth, 5);
  const Isometry3d map_T_world = geometry::FromPlanar(truth.x(), truth.y(), truth.z());
  auto in_world = [&](double x, double y) {
    return Eigen::Vector2d((map_T_world.inverse() * Vector3d(x, y, 0.0)).head<2>());
  };
  ReanchorOptions options;
  options.distance_m = 2.5;  // the service's
  for (const double offset : {0.08, 0.3}) {
    Reanchorer reanchorer(field, options);
    Isometry3d in_use = geometry::FromPlanar(truth.x() + offset, truth.y(), truth.z());
    in_use.translation().z() = 1.2;
    reanchorer.SetAnchor(in_use, in_world(40.0, 45.0), 0.0);
    const Eigen::Vector2d device =
        in_world(40.0 + 2.6 * std::cos(-1.98), 45.0 + 2.6 * std::sin(-1.98));
    const Reanchorer::Attempt a = reanchorer.Update(10.0, device, mesh, kFloor);
    ASSERT_TRUE(a.attempted);
    ASSERT_TRUE(a.alignment.accepted) << a.alignment.reason;  // the match itself is right
    if (offset < 0.1) {
      EXPECT_TRUE(a.accepted) << a.reason;
    } else {
      EXPECT_FALSE(a.accepted);
      EXPECT_NE(a.reason.find("more than drift over 2.60 m explains"), std::string::npos)
          << a.reason;
    }
  }
}

TEST(Alignment, AGuessBeyondTheBasinIsRefusedNotAcceptedWrongly) {
  const OccupancyGrid map = Willow();
  const ChamferField field(map);
  const auto mesh = MeshOf(map, Vector3d::Zero());
  for (const Vector3d& guess :
       {Vector3d(3.0, 2.0, 0.0), Vector3d(0.0, 0.0, 1.2), Vector3d(-4.0, 1.0, -0.8)}) {
    const AlignmentResult r = Align(mesh, kFloor, field, guess);
    EXPECT_FALSE(r.accepted) << "guess " << guess.transpose() << " accepted at " << r.x << ", "
                             << r.y << ", " << r.yaw;
    EXPECT_FALSE(r.reason.empty());
  }
}

TEST(Alignment, AMeshFromAnotherBuildingIsRefused) {
  auto depot = LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/depot.yaml");
  ASSERT_TRUE(depot.ok());
  const OccupancyGrid willow = Willow();
  const ChamferField field(willow);
  const AlignmentResult r =
      Align(MeshOf(*depot, Vector3d(10.0, 10.0, 0.0)), kFloor, field, {10.0, 10.0, 0.0});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("of the HoloLens walls match the floor map; move the guess closer or "
                          "scan more of the room"),
            std::string::npos)
      << r.reason;
}

TEST(Alignment, TooLittleMeshIsRefused) {
  const ChamferField field(Willow());
  geometry::TriangleMesh mesh;
  mesh.vertices = {{0, 0, -1.2}, {1, 0, -1.2}, {0, 1, -1.2}};  // floor only
  mesh.triangles = {{0, 1, 2}};
  const AlignmentResult r = Align(mesh, kFloor, field, Vector3d::Zero());
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("too few walls"), std::string::npos);
}

TEST(MapCapture, RoundTripsThroughTheMapLoaderAndMatchesTheWalls) {
  const OccupancyGrid map = Willow();
  auto captured = CaptureMap(MeshOf(map, Vector3d::Zero()), kFloor, {0.1, 0.1, 2.0, 0.1});
  ASSERT_TRUE(captured.ok()) << captured.error();
  const std::string yaml = holonav::testing::FreshTestDir() + "/captured.yaml";
  ASSERT_TRUE(WriteMapServerMap(*captured, yaml).ok);
  auto loaded = LoadMapServerMap(yaml);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  ASSERT_EQ(loaded->data.size(), captured->data.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < loaded->data.size(); ++i) {
    if (loaded->data[i] != captured->data[i] && differ++ < 3) {
      ADD_FAILURE() << "cell " << i << ": " << int(captured->data[i]) << " -> "
                    << int(loaded->data[i]);
    }
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_NEAR(loaded->origin.x(), captured->origin.x(), 1e-9);
  // Captured occupied cells lie on the true map's walls (the free-space boundary), within a cell.
  std::size_t occupied = 0, on_wall = 0;
  for (int y = 0; y < captured->height; ++y) {
    for (int x = 0; x < captured->width; ++x) {
      if (captured->At({x, y}) != kOccupied) continue;
      ++occupied;
      const Eigen::Vector2d p = captured->CellCenter({x, y});
      bool near_wall = false;
      for (double dx : {-0.1, 0.0, 0.1}) {
        for (double dy : {-0.1, 0.0, 0.1}) {
          const auto c = map.CellAt(p.x() + dx, p.y() + dy);
          near_wall |= c && map.At(*c) != kFree;
        }
      }
      on_wall += near_wall;
    }
  }
  EXPECT_GT(occupied, 2000u);
  EXPECT_GT(static_cast<double>(on_wall) / occupied, 0.97);
}

}  // namespace
}  // namespace holonav::nav

namespace holonav::nav {
namespace {

/// A straight corridor, 2 m wide and `length_m` long along x at 0.05 m, with optional door
/// recesses (1 m wide, 0.5 m deep) in its upper wall at the given x.
OccupancyGrid Corridor(double length_m, const std::vector<double>& recesses_x = {}) {
  OccupancyGrid g;
  g.resolution = 0.05;
  g.width = static_cast<int>(length_m / g.resolution);
  g.height = 80;  // 4 m: the corridor from y = 1 to 3
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, kOccupied);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const double px = (x + 0.5) * g.resolution, py = (y + 0.5) * g.resolution;
      bool free = py > 1.0 && py < 3.0 && px > 0.5 && px < length_m - 0.5;
      for (double rx : recesses_x) free |= std::abs(px - rx) < 0.5 && py >= 3.0 && py < 3.5;
      if (free) g.data[static_cast<std::size_t>(y) * g.width + x] = kFree;
    }
  }
  return g;
}

// Along a corridor without features every shift fits as well: refused as ambiguous, not
// accepted at the guess. One door recess in view makes it distinct, and right.
TEST(Alignment, AFeaturelessCorridorIsAmbiguousADoorMakesItDistinct) {
  AlignmentOptions options;
  options.local_radius_m = 4.0;
  options.local_centre_in_world = Eigen::Vector2d(20.0, 2.0);  // world = map here
  options.pivot_in_world = options.local_centre_in_world;
  const Vector3d guess(0.5, 0.1, 0.05);  // map_T_world: 0.5 m along, 0.1 m across, 3 degrees
  const OccupancyGrid plain = Corridor(40.0);
  const AlignmentResult ambiguous =
      Align(MeshOf(plain, Vector3d::Zero()), kFloor, ChamferField(plain), guess, options);
  EXPECT_FALSE(ambiguous.accepted);
  EXPECT_NE(ambiguous.reason.find("ambiguous"), std::string::npos) << ambiguous.reason;
  const OccupancyGrid door = Corridor(40.0, {21.0});
  const AlignmentResult distinct =
      Align(MeshOf(door, Vector3d::Zero()), kFloor, ChamferField(door), guess, options);
  ASSERT_TRUE(distinct.accepted) << distinct.reason;
  EXPECT_LT(std::hypot(distinct.x, distinct.y), 0.02);
  EXPECT_GT(distinct.distinctness, options.distinct_sigmas);
}

// Walls by height: a box as tall as a table gives no wall points, a wall does.
TEST(Alignment, FurnitureBelowWallTopIsNotAWall) {
  geometry::TriangleMesh mesh;
  auto quad = [&](const Vector3d& a, const Vector3d& b, double top) {
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(),
                         {a, b, b + Vector3d(0, 0, top), a + Vector3d(0, 0, top)});
    mesh.triangles.push_back({base, base + 1, base + 2});
    mesh.triangles.push_back({base, base + 2, base + 3});
  };
  const double floor_z = -1.2;
  quad({0, 0, floor_z}, {3, 0, floor_z}, 2.5);                              // a wall along y = 0
  for (double y : {1.0, 1.8}) quad({1, y, floor_z}, {2, y, floor_z}, 0.9);  // a table's sides
  const AlignmentOptions options;
  const auto points = RenderWallPoints(mesh, kFloor, 0.05, options);
  ASSERT_FALSE(points.empty());
  for (const Eigen::Vector2d& p : points) EXPECT_LT(std::abs(p.y()), 0.06) << p.transpose();
  AlignmentOptions every_point = options;
  every_point.wall_top_m = 0.0;
  EXPECT_GT(RenderWallPoints(mesh, kFloor, 0.05, every_point).size(), points.size() + 30);
}

// A site that changed (furniture, people, glass, open doors, a 1 % scale error about the
// device) aligns from a guess 0.9 m and 18 degrees off at the device; the scale is found.
TEST(Alignment, AChangedSiteAlignsAtTheDevice) {
  const OccupancyGrid map = Willow();
  const ChamferField field(map);
  const Eigen::Vector2d device(40.0, 45.0);  // willow's long corridor
  const Vector3d truth(3.0, -2.0, 0.7);
  Isometry3d map_T_world = geometry::FromPlanar(truth.x(), truth.y(), truth.z());
  map_T_world.translation().z() = 1.2;
  sim::SpatialMeshOptions mesh_options;
  mesh_options.seed = 9;
  sim::SiteChanges& c = mesh_options.changes;
  c.furniture_per_100m2 = 4.0;
  c.people_per_100m2 = 2.0;
  c.glass_per_100m = 3.0;
  c.door_leaves_per_100m = 2.0;
  c.scale_error = 0.01;
  c.scale_centre_in_map = c.centre_in_map = device;
  c.radius_m = 9.0;
  const auto mesh = sim::MakeSpatialMesh(map, map_T_world.inverse(Eigen::Isometry), mesh_options);
  const Eigen::Vector2d device_in_world =
      (map_T_world.inverse(Eigen::Isometry) * Vector3d(device.x(), device.y(), 0.0)).head<2>();
  AlignmentOptions options;
  options.pivot_in_world = options.local_centre_in_world = device_in_world;
  options.local_radius_m = 8.0;
  const double yaw = truth.z() + 18.0 * M_PI / 180.0;
  const Eigen::Vector2d t =
      device + Eigen::Vector2d(0.6, -0.67) - Eigen::Rotation2Dd(yaw) * device_in_world;
  const AlignmentResult r = Align(mesh, kFloor, field, {t.x(), t.y(), yaw}, options);
  ASSERT_TRUE(r.accepted) << r.reason;
  const Eigen::Vector2d at_device =
      Eigen::Vector2d(r.x, r.y) + Eigen::Rotation2Dd(r.yaw) * device_in_world;
  EXPECT_LT((at_device - device).norm(), 0.05);
  EXPECT_LT(std::abs(std::remainder(r.yaw - truth.z(), 2 * M_PI)), 0.5 * M_PI / 180.0);
  EXPECT_NEAR(r.scale_error, 0.01, 0.004);
}

}  // namespace
}  // namespace holonav::nav
