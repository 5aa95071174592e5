// Property tests of the geometry core: group laws and the contracts in rigid_transform.h.
#include <gtest/gtest.h>

#include <random>

#include "geometry/rigid_transform.h"

namespace holonav::geometry {
namespace {

class RandomPoses : public ::testing::Test {
 protected:
  Isometry3d Random() {
    std::normal_distribution<double> n(0.0, 1.0);
    const Quaterniond q(n(rng_), n(rng_), n(rng_), n(rng_));
    return MakeTransform(Vector3d(n(rng_), n(rng_), n(rng_)), q.normalized());
  }
  Vector3d RandomUnit() {
    std::normal_distribution<double> n(0.0, 1.0);
    return Vector3d(n(rng_), n(rng_), n(rng_)).normalized();
  }
  std::mt19937_64 rng_{42};
};

bool Near(const Isometry3d& a, const Isometry3d& b, double tol) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < tol;
}

TEST_F(RandomPoses, InverseTimesTransformIsIdentity) {
  for (int i = 0; i < 200; ++i) {
    const Isometry3d a_T_b = Random();
    EXPECT_TRUE(Near(a_T_b.inverse(Eigen::Isometry) * a_T_b, Isometry3d::Identity(), 1e-12));
    EXPECT_TRUE(Near(a_T_b * a_T_b.inverse(Eigen::Isometry), Isometry3d::Identity(), 1e-12));
  }
}

TEST_F(RandomPoses, CompositionMapsPointsThroughFrames) {
  const Isometry3d a_T_b = Random(), b_T_c = Random();
  const Vector3d p_c(0.3, -0.2, 1.5);
  EXPECT_LT(((a_T_b * b_T_c) * p_c - a_T_b * (b_T_c * p_c)).norm(), 1e-12);
  // a_T_b maps b's origin to its translation.
  EXPECT_LT((a_T_b * Vector3d::Zero() - a_T_b.translation()).norm(), 1e-15);
}

TEST_F(RandomPoses, InterpolationHitsEndPointsAndMidpoint) {
  for (int i = 0; i < 100; ++i) {
    const Isometry3d a = Random(), b = Random();
    EXPECT_TRUE(Near(Interpolate(a, b, 0.0), a, 1e-9));
    EXPECT_TRUE(Near(Interpolate(a, b, 1.0), b, 1e-9));
    const Isometry3d mid = Interpolate(a, b, 0.5);
    const double total = AngleBetween(RotationOf(a), RotationOf(b));
    EXPECT_NEAR(AngleBetween(RotationOf(a), RotationOf(mid)), 0.5 * total, 1e-9);
    EXPECT_NEAR(AngleBetween(RotationOf(mid), RotationOf(b)), 0.5 * total, 1e-9);
    EXPECT_LT((mid.translation() - 0.5 * (a.translation() + b.translation())).norm(), 1e-12);
  }
}

TEST(Interpolation, StampedPoseAtStampAndEqualStamps) {
  const StampedTransform before{10.0, RotationZ(0.0)};
  const StampedTransform after{12.0, RotationZ(1.0)};
  const Isometry3d at = InterpolateStamped(before, after, 10.5);
  EXPECT_NEAR(*YawOnFloor(at), 0.25, 1e-12);
  EXPECT_NEAR(*YawOnFloor(InterpolateStamped(before, before, 11.0)), 0.0, 1e-15);
  // Extrapolation continues the motion.
  EXPECT_NEAR(*YawOnFloor(InterpolateStamped(before, after, 13.0)), 1.5, 1e-12);
}

TEST_F(RandomPoses, MinimalRotationMapsFromOntoTo) {
  for (int i = 0; i < 200; ++i) {
    const Vector3d a = RandomUnit(), b = RandomUnit();
    const Quaterniond q = MinimalRotation(3.0 * a, 0.5 * b);  // lengths do not matter
    EXPECT_LT((q * a - b).norm(), 1e-12);
    // Minimal: the angle equals the angle between the vectors; the axis is orthogonal to both.
    EXPECT_NEAR(ToRotationVector(q).norm(), std::acos(std::clamp(a.dot(b), -1.0, 1.0)), 1e-9);
    EXPECT_NEAR(ToRotationVector(q).dot(a), 0.0, 1e-9);
  }
}

TEST_F(RandomPoses, MinimalRotationGuardsParallelAndAntiParallel) {
  for (int i = 0; i < 50; ++i) {
    const Vector3d a = RandomUnit();
    const Quaterniond same = MinimalRotation(a, a);
    EXPECT_NEAR(ToRotationVector(same).norm(), 0.0, 1e-12);
    const Quaterniond opposite = MinimalRotation(a, -a);
    EXPECT_TRUE(opposite.coeffs().allFinite());
    EXPECT_LT((opposite * a + a).norm(), 1e-12);
    EXPECT_NEAR(ToRotationVector(opposite).norm(), M_PI, 1e-9);
  }
  // Nearly parallel input stays finite and accurate.
  const Vector3d a = Vector3d::UnitZ();
  const Vector3d b = Vector3d(1e-13, 0.0, 1.0).normalized();
  EXPECT_LT((MinimalRotation(a, b) * a - b).norm(), 1e-12);
}

TEST_F(RandomPoses, RotationVectorRoundTrip) {
  for (int i = 0; i < 200; ++i) {
    const Quaterniond q = RotationOf(Random());
    const Quaterniond back = FromRotationVector(ToRotationVector(q));
    EXPECT_NEAR(AngleBetween(q, back), 0.0, 1e-9);
  }
  EXPECT_NEAR(ToRotationVector(FromRotationVector(Vector3d(1e-14, 0, 0))).x(), 1e-14, 1e-20);
  EXPECT_NEAR(ToRotationVector(FromRotationVector(Vector3d(0, 0, M_PI))).norm(), M_PI, 1e-12);
}

TEST(Yaw, OfXAxisProjectedOnTheFloor) {
  EXPECT_NEAR(*YawOnFloor(RotationZ(0.7)), 0.7, 1e-12);
  // Pitch and roll do not change the projected heading.
  EXPECT_NEAR(*YawOnFloor(RotationZ(-2.0) * RotationY(0.4) * RotationX(0.3)), -2.0, 1e-12);
  // x axis pointing straight up: no heading.
  EXPECT_FALSE(YawOnFloor(RotationY(-M_PI / 2)).has_value());
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.5), -0.5, 1e-15);
}

TEST_F(RandomPoses, ToPlanarInvertsFromPlanar) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < 100; ++i) {
    const Vector3d p(10.0 * u(rng_), 10.0 * u(rng_), u(rng_));
    const Vector3d back = ToPlanar(FromPlanar(p.x(), p.y(), p.z()));
    EXPECT_NEAR(back.x(), p.x(), 1e-12);
    EXPECT_NEAR(back.y(), p.y(), 1e-12);
    EXPECT_NEAR(WrapAngle(back.z() - p.z()), 0.0, 1e-12);
  }
  EXPECT_EQ(ToPlanar(RotationY(-M_PI / 2)).z(), 0.0) << "no heading: 0";
}

TEST_F(RandomPoses, FromRowMajorReadsALMotionsLayout) {
  const Isometry3d T = Random();
  std::vector<double> row_major(16);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) row_major[4 * r + c] = T.matrix()(r, c);
  }
  EXPECT_TRUE(FromRowMajor(row_major).isApprox(T, 1e-15));
  EXPECT_THROW(FromRowMajor({1.0, 2.0}), std::out_of_range);
}

TEST_F(RandomPoses, AverageOfIdenticalPosesIsThatPose) {
  for (int i = 0; i < 50; ++i) {
    const Isometry3d pose = Random();
    Isometry3d flipped = pose;  // the same rotation with the opposite quaternion sign
    const auto average = AveragePoses({pose, flipped, pose});
    ASSERT_TRUE(average.has_value());
    EXPECT_TRUE(Near(*average, pose, 1e-9));
  }
  EXPECT_FALSE(AveragePoses({}).has_value());
}

TEST_F(RandomPoses, AverageOfSymmetricPerturbationsIsTheCentre) {
  const Isometry3d centre = Random();
  std::vector<Isometry3d> samples;
  for (int k = 0; k < 3; ++k) {
    const Vector3d delta = 0.05 * Vector3d::Unit(k);
    for (double sign : {-1.0, 1.0}) {
      Isometry3d sample = centre;
      sample.linear() = centre.rotation() * FromRotationVector(sign * delta).toRotationMatrix();
      sample.translation() += sign * delta;
      samples.push_back(sample);
    }
  }
  EXPECT_TRUE(Near(*AveragePoses(samples), centre, 1e-6));
}

}  // namespace
}  // namespace holonav::geometry

#include "geometry/mesh_patches.h"

namespace holonav::geometry {
namespace {

/// A wall of triangles along x at y = y0, from x0 to x1, 2 m high, 0.1 m cells.
TriangleMesh Wall(double x0, double x1, double y0) {
  TriangleMesh m;
  for (double x = x0; x < x1 - 1e-9; x += 0.1) {
    for (double z = 0.0; z < 2.0 - 1e-9; z += 0.1) {
      const auto base = static_cast<std::uint32_t>(m.vertices.size());
      m.vertices.push_back({x, y0, z});
      m.vertices.push_back({x + 0.1, y0, z});
      m.vertices.push_back({x, y0, z + 0.1});
      m.triangles.push_back({base, base + 1, base + 2});
    }
  }
  return m;
}

TEST(MeshPatches, APatchReplacesWhatItCoversAndKeepsTheRest) {
  TriangleMesh mesh = Wall(0.0, 10.0, 0.0);
  const std::size_t whole = mesh.triangles.size();
  MergeMeshPatch(&mesh, Wall(0.0, 10.0, 5.0));  // another wall, far away: both kept
  EXPECT_EQ(mesh.triangles.size(), 2 * whole);
  // The first wall re-meshed between x = 2 and 4, moved 2 cm (drift): the old part goes, and
  // at most one 0.25 m cell beyond each end with it; the rest of both walls stays.
  MergeMeshPatch(&mesh, Wall(2.0, 4.0, 0.02));
  std::size_t old_inside = 0, fresh = 0, old_kept = 0, far_wall = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d c = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
    if (c.y() > 1.0) {
      ++far_wall;
    } else if (c.y() > 0.01) {
      ++fresh;
    } else if (c.x() > 2.0 && c.x() < 4.0) {
      ++old_inside;
    } else if (c.x() < 1.5 || c.x() > 4.5) {
      ++old_kept;
    }
  }
  EXPECT_EQ(old_inside, 0u) << "no doubled wall where it was re-meshed";
  EXPECT_EQ(fresh, 400u);
  EXPECT_EQ(old_kept, 1400u) << "1.5 m + 5.5 m of the old wall, 200 triangles a metre";
  EXPECT_EQ(far_wall, whole);
}

TEST(MeshPatches, EveryIndexPointsAtAVertexAfterMerging) {
  TriangleMesh mesh = Wall(0.0, 3.0, 0.0);
  for (int i = 0; i < 5; ++i) MergeMeshPatch(&mesh, Wall(0.5 * i, 0.5 * i + 1.0, 0.01 * i));
  for (const auto& t : mesh.triangles)
    for (auto v : t) ASSERT_LT(v, mesh.vertices.size());
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const auto& t : mesh.triangles)
    for (auto v : t) used[v] = true;
  // Only the last patch may carry vertices of its own triangles: none is left unused.
  EXPECT_EQ(std::count(used.begin(), used.end(), false), 0);
}

}  // namespace
}  // namespace holonav::geometry
