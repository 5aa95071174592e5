// Anchor alignment and map capture (method.md §4) on the simulated HoloLens mesh.
#include "alignment/alignment.h"

#include <gtest/gtest.h>

#include "alignment/map_capture.h"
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
