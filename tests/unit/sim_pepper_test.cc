// The simulated Pepper against hand computation and its documented noise model.
#include "sdk/sim/sim_pepper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "geometry/rigid_transform.h"

namespace holonav::sim {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

struct Robot {
  explicit Robot(SimPepperOptions options = {}) : pepper(options, memory) { pepper.wakeUp(); }
  SimMemory memory;
  SimPepper pepper;
};

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}
double Stddev(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

TEST(PepperKinematics, HeadAndTorsoHeightsAtZeroAngles) {
  const JointAngles zero{};
  const Isometry3d foot_T_head = HeadTFoot(zero).inverse(Eigen::Isometry);
  EXPECT_NEAR(foot_T_head.translation().z(), 0.9899, 1e-12);  // 0.820 + 0.1699
  EXPECT_NEAR(foot_T_head.translation().x(), -0.038, 1e-12);
  EXPECT_NEAR(foot_T_head.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(TorsoTFoot(zero).inverse(Eigen::Isometry).translation().z(), 0.820, 1e-12);
}

TEST(PepperKinematics, HeadJointsRotateAboutTheHeadOrigin) {
  JointAngles q{};
  q[kHeadYaw] = 0.5;
  q[kHeadPitch] = -0.3;
  const Isometry3d foot_T_head = HeadTFoot(q).inverse(Eigen::Isometry);
  // Both head axes pass through the head origin: its position does not move.
  EXPECT_LT((foot_T_head.translation() - Vector3d(-0.038, 0, 0.9899)).norm(), 1e-12);
  const Eigen::Matrix3d expected =
      (geometry::RotationZ(0.5) * geometry::RotationY(-0.3)).rotation();
  EXPECT_LT((foot_T_head.rotation() - expected).norm(), 1e-12);
}

TEST(PepperKinematics, HipPitchTiltsTheTorsoAboutTheHipJoint) {
  JointAngles q{};
  const double theta = 0.1;
  q[kHipPitch] = theta;
  const Isometry3d foot_T_head = HeadTFoot(q).inverse(Eigen::Isometry);
  // Hip pitch joint at 0.334 + 0.268 = 0.602 m; head 0.3879 m above it, 0.038 m behind.
  // The torso turns by -theta about y seen from the foot: head = (0,0,0.602) + Ry(-theta) r.
  const Vector3d r(-0.038, 0.0, 0.1699 + 0.139 + 0.079);
  const Vector3d expected = Vector3d(0, 0, 0.602) + geometry::RotationY(-theta).rotation() * r;
  EXPECT_LT((foot_T_head.translation() - expected).norm(), 1e-12);
}

TEST(SimPepper, JointsAreClampedToTheirLimits) {
  Robot robot;
  robot.pepper.setAngles({"HeadYaw", "HeadPitch"}, {3.0, -1.0}, 1.0);
  robot.pepper.Advance(2.0);
  const auto q = robot.pepper.getAngles({"HeadYaw", "HeadPitch"}, false);
  EXPECT_DOUBLE_EQ(q[0], 2.08567);
  EXPECT_DOUBLE_EQ(q[1], -0.706858);
  robot.pepper.setAngles({"HeadPitch"}, {5.0}, 1.0);
  robot.pepper.Advance(2.0);
  EXPECT_DOUBLE_EQ(robot.pepper.getAngles({"HeadPitch"}, false)[0], 0.637045);
}

TEST(SimPepper, JointsRespectTheSpeedFraction) {
  Robot robot;
  robot.pepper.setAngles({"HeadYaw"}, {2.0}, 0.5);
  robot.pepper.Advance(0.1);
  const double speed = 0.5 * 7.33998;
  EXPECT_LE(robot.pepper.TrueJoints()[kHeadYaw], speed * 0.1 + 1e-9);
  EXPECT_GT(robot.pepper.TrueJoints()[kHeadYaw], 0.9 * speed * 0.1 - 0.02);
}

TEST(SimPepper, UnknownNamesAndBadListsThrowLikeALMotion) {
  Robot robot;
  EXPECT_THROW(robot.pepper.setAngles({"Nose"}, {0.1}, 0.5), std::invalid_argument);
  EXPECT_THROW(robot.pepper.setAngles({"HeadYaw"}, {0.1, 0.2}, 0.5), std::invalid_argument);
  EXPECT_THROW(robot.pepper.setAngles({"HeadYaw"}, {0.1}, 1.5), std::invalid_argument);
  EXPECT_THROW(robot.pepper.getTransform("Tail", sdk::Space::kTorso, false), std::invalid_argument);
  EXPECT_THROW(robot.pepper.move(NAN, 0, 0), std::invalid_argument);
}

TEST(SimPepper, EncodersLagTheTrueAngleBy60ms) {
  Robot robot;
  // Constant-speed ramp: after the servo settles, lag = (true - encoder) / speed.
  robot.pepper.setAngles({"HeadYaw"}, {2.0}, 0.2);
  robot.pepper.Advance(0.3);
  std::vector<double> lags;
  for (int i = 0; i < 80; ++i) {
    robot.pepper.Step();
    const double speed = 0.2 * 7.33998;
    lags.push_back(
        (robot.pepper.TrueJoints()[kHeadYaw] - robot.pepper.getAngles({"HeadYaw"}, true)[0]) /
        speed);
  }
  EXPECT_NEAR(Mean(lags), 0.060, 0.002);
}

TEST(SimPepper, EncoderNoiseAndQuantisation) {
  Robot robot;
  robot.pepper.setAngles({"HeadPitch"}, {0.2}, 0.5);
  robot.pepper.Advance(1.0);
  std::vector<double> readings;
  const double count = 2.0 * M_PI / 4096.0;
  for (int i = 0; i < 4000; ++i) {
    const double r = robot.pepper.getAngles({"HeadPitch"}, true)[0];
    EXPECT_NEAR(std::remainder(r, count), 0.0, 1e-12);  // a whole number of 12-bit counts
    readings.push_back(r);
  }
  // sigma^2 = 0.002^2 + count^2 / 12 (noise, then rounding).
  EXPECT_NEAR(Stddev(readings), std::sqrt(0.002 * 0.002 + count * count / 12.0), 0.0002);
  EXPECT_NEAR(Mean(readings), 0.2, 0.0002);
}

TEST(SimPepper, TorsoSwayFollowsHeadAccelerationAndEncodersMissIt) {
  Robot robot;
  double max_sway = 0.0, max_hip_encoder = 0.0, max_tilt = 0.0;
  robot.pepper.AddStepListener([&](double t) {
    robot.pepper.setAngles({"HeadYaw", "HeadPitch"},
                           {std::sin(2 * M_PI * 1.2 * t), 0.5 * std::sin(2 * M_PI * 1.5 * t)}, 1.0);
  });
  robot.pepper.Advance(1.0);  // past the start-up transient of the sine commands
  for (int i = 0; i < 1000; ++i) {
    robot.pepper.Step();
    max_sway = std::max(max_sway, robot.pepper.SwayRad().cwiseAbs().maxCoeff());
    max_hip_encoder =
        std::max(max_hip_encoder, std::abs(robot.pepper.getAngles({"HipPitch"}, true)[0]));
    // Tilt between the true head and the encoder-only chain (lag aside: compare z axes).
    JointAngles q = robot.pepper.TrueJoints();
    const Vector3d z_true = robot.pepper.TrueFootTHead().rotation().col(2);
    const Vector3d z_joints = HeadTFoot(q).inverse(Eigen::Isometry).rotation().col(2);
    max_tilt = std::max(max_tilt, std::acos(std::clamp(z_true.dot(z_joints), -1.0, 1.0)));
  }
  EXPECT_GT(max_sway, 0.03);  // "~0.05 rad at violent head motion"
  EXPECT_LT(max_sway, 0.08);
  EXPECT_LT(max_hip_encoder, 0.01);     // encoders: noise only
  EXPECT_GE(max_tilt, 0.9 * max_sway);  // the true head tilts by the sway
  EXPECT_LE(max_tilt, 1.5 * max_sway);
}

TEST(SimPepper, NoSwayWhenStill) {
  Robot robot;
  robot.pepper.angleInterpolationWithSpeed({"HeadYaw"}, {0.7}, 0.3);
  robot.pepper.Advance(1.0);
  EXPECT_LT(robot.pepper.SwayRad().norm(), 1e-6);
}

TEST(SimPepper, BaseVelocityAndAccelerationLimits) {
  Robot robot;
  robot.pepper.move(1.0, 0.0, 5.0);  // far beyond the limits
  robot.pepper.Advance(0.5);
  auto v = robot.pepper.getRobotVelocity();
  EXPECT_NEAR(v[0], 0.3 * 0.5, 1e-3);   // still accelerating at 0.3 m/s^2
  EXPECT_NEAR(v[2], 0.75 * 0.5, 1e-3);  // 0.75 rad/s^2
  robot.pepper.Advance(3.0);
  v = robot.pepper.getRobotVelocity();
  EXPECT_NEAR(std::hypot(v[0], v[1]), 0.35, 1e-9);
  EXPECT_NEAR(v[2], 1.0, 1e-9);
  EXPECT_TRUE(robot.pepper.moveIsActive());
  robot.pepper.stopMove();
  robot.pepper.Advance(3.0);
  EXPECT_FALSE(robot.pepper.moveIsActive());
  SimPepperOptions too_fast;
  too_fast.max_linear_speed = 0.6;
  EXPECT_FALSE(too_fast.Validate().ok);
  EXPECT_NE(too_fast.Validate().message.find("hard cap"), std::string::npos);
}

TEST(SimPepper, OdometrySlipStatistics) {
  std::vector<double> distance_errors, rotation_errors;
  for (int seed = 1; seed <= 120; ++seed) {
    SimPepperOptions options;
    options.seed = seed;
    Robot robot(options);
    ASSERT_TRUE(robot.pepper.moveTo(1.0, 0.0, 0.0));
    const double true_x = robot.pepper.TrueMapTFoot().translation().x();
    distance_errors.push_back(robot.pepper.getRobotPosition(true)[0] - true_x);
    const double yaw0 = *geometry::YawOnFloor(robot.pepper.TrueMapTFoot());
    const double odom0 = robot.pepper.getRobotPosition(true)[2];
    ASSERT_TRUE(robot.pepper.moveTo(0.0, 0.0, 1.0));
    const double true_turn = *geometry::YawOnFloor(robot.pepper.TrueMapTFoot()) - yaw0;
    rotation_errors.push_back(
        geometry::WrapAngle(robot.pepper.getRobotPosition(true)[2] - odom0 - true_turn));
  }
  // 1 % of 1 m and 2 % of 1 rad, +-30 % for 120 samples.
  EXPECT_NEAR(Stddev(distance_errors), 0.01, 0.003);
  EXPECT_NEAR(Mean(distance_errors), 0.0, 0.003);
  EXPECT_NEAR(Stddev(rotation_errors), 0.02, 0.006);
}

TEST(SimPepper, CollisionStopsTheBaseAndRaisesAnEvent) {
  SimPepperOptions options;
  options.is_occupied = [](double x, double) { return x > 1.0; };
  Robot robot(options);
  bool event = false;
  auto subscription =
      robot.memory.subscriber("ALMotion/MoveFailed", [&](const auto&) { event = true; });
  EXPECT_FALSE(robot.pepper.moveTo(2.0, 0.0, 0.0));
  EXPECT_TRUE(event);
  EXPECT_EQ(robot.pepper.CollisionCount(), 1);
  EXPECT_LT(robot.pepper.TrueMapTFoot().translation().x(), 1.0 - 0.25 + 1e-9);
  EXPECT_GT(robot.pepper.TrueMapTFoot().translation().x(), 0.7);
  EXPECT_FALSE(robot.pepper.moveIsActive());
}

TEST(SimPepper, GetTransformComposesOdometryAndJoints) {
  Robot robot;
  robot.pepper.moveTo(0.5, 0.2, 0.3);
  robot.pepper.angleInterpolationWithSpeed({"HeadYaw", "HeadPitch"}, {0.4, -0.2}, 0.5);
  const auto m = robot.pepper.getTransform("Head", sdk::Space::kWorld, false);
  Isometry3d odom_T_head = Isometry3d::Identity();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) odom_T_head.matrix()(r, c) = m[4 * r + c];
  const Isometry3d expected =
      robot.pepper.OdomTFoot() * HeadTFoot(robot.pepper.TrueJoints()).inverse(Eigen::Isometry);
  EXPECT_LT((odom_T_head.matrix() - expected.matrix()).norm(), 1e-12);
  const auto pos = robot.pepper.getRobotPosition(false);
  EXPECT_NEAR(pos[0], 0.5, 0.01);
  EXPECT_NEAR(pos[1], 0.2, 0.01);
  EXPECT_NEAR(pos[2], 0.3, 0.01);
}

TEST(SimPepper, DeterministicForASeed) {
  auto run = [](std::uint64_t seed) {
    SimPepperOptions options;
    options.seed = seed;
    Robot robot(options);
    robot.pepper.move(0.2, 0.1, 0.3);
    std::vector<double> out;
    for (int i = 0; i < 200; ++i) {
      robot.pepper.Step();
      out.push_back(robot.pepper.getAngles({"HeadYaw"}, true)[0]);
      out.push_back(robot.pepper.getRobotPosition(true)[0]);
    }
    return out;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(SimPepper, NothingMovesBeforeWakeUp) {
  SimMemory memory;
  SimPepper pepper({}, memory);
  pepper.setAngles({"HeadYaw"}, {1.0}, 1.0);
  pepper.move(0.3, 0, 0);
  pepper.Advance(1.0);
  EXPECT_EQ(pepper.TrueJoints()[kHeadYaw], 0.0);
  EXPECT_EQ(pepper.TrueMapTFoot().translation().x(), 0.0);
  EXPECT_FALSE(pepper.robotIsWakeUp());
}

}  // namespace
}  // namespace holonav::sim
