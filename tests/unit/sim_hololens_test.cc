// The simulated HoloLens: the true chain, its clock and latency, noise, drift, loss, floor.
#include "sdk/sim/sim_hololens.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "behavior/device_feed.h"
#include "geometry/rigid_transform.h"

namespace holonav::sim {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

SimHoloLensOptions Noiseless() {
  SimHoloLensOptions o;
  o.latency_jitter_s = 0.0;
  o.position_noise_m = o.rotation_noise_rad = 0.0;
  o.drift_fraction = o.yaw_drift_rad_per_m = 0.0;
  o.floor_plane_normal_noise_rad = o.floor_plane_height_noise_m = 0.0;
  o.map_T_world_planar = Vector3d(2.0, -1.0, 0.4);
  return o;
}

struct Rig {
  explicit Rig(SimHoloLensOptions device = {}, SimPepperOptions robot = {})
      : pepper(robot, memory), hololens(device, pepper) {
    pepper.wakeUp();
    hololens.SetListener([this](const DeviceMeasurement& m) { received.push_back(m); });
  }
  SimMemory memory;
  SimPepper pepper;
  SimHoloLens hololens;
  std::vector<DeviceMeasurement> received;
};

double Stddev(const std::vector<double>& v) {
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

TEST(SimHoloLens, NoiselessPoseIsTheTrueChain) {
  Rig rig(Noiseless());
  rig.pepper.moveTo(0.4, 0.1, 0.2);
  rig.pepper.angleInterpolationWithSpeed({"HeadYaw", "HeadPitch"}, {0.5, -0.3}, 0.3);
  rig.pepper.Advance(2.0);  // the servo settles exponentially
  rig.received.clear();
  rig.pepper.Advance(0.5);
  ASSERT_FALSE(rig.received.empty());
  const DeviceMeasurement& m = rig.received.back();
  const Isometry3d world_T_map = rig.hololens.Options().MapTWorld().inverse(Eigen::Isometry);
  const Isometry3d expected =
      world_T_map * rig.pepper.TrueMapTFoot() * rig.pepper.TrueFootTHead() * PaperHeadTDevice();
  EXPECT_LT((m.sample.world_T_device.matrix() - expected.matrix()).norm(), 1e-9);
  EXPECT_TRUE(m.sample.tracking_ok);
  // Device clock = robot clock + offset; arrival = + latency.
  EXPECT_NEAR(m.sample.stamp, m.true_time_s + 1000.0, 1e-9);
  EXPECT_NEAR(m.sample.received - m.true_time_s, 0.030, 1e-9);
  // The floor sample from the sent plane: the device's height in the map and the map's up
  // axis in the device frame.
  const calibration::FloorSample floor =
      behavior::FloorSampleFromPlane(m.floor_plane_world, m.sample.world_T_device);
  const double height =
      (rig.hololens.Options().MapTWorld() * m.true_world_T_device).translation().z();
  EXPECT_NEAR(floor.height_m, height, 1e-12);
  EXPECT_LT(
      (floor.normal_in_device - m.true_world_T_device.rotation().transpose() * Vector3d::UnitZ())
          .norm(),
      1e-12);
}

TEST(SimHoloLens, PaperMountIsTheTableOneMean) {
  const Isometry3d head_T_device = PaperHeadTDevice();
  EXPECT_NEAR(head_T_device.translation().x(), 0.083285, 1e-12);
  EXPECT_NEAR(geometry::ToRotationVector(geometry::RotationOf(head_T_device)).norm(), 1.66594,
              1e-9);
}

TEST(SimHoloLens, RateLatencyAndJitterAsDocumented) {
  Rig rig;
  rig.pepper.Advance(10.0);
  EXPECT_NEAR(static_cast<double>(rig.received.size()), 600.0, 3.0);
  std::vector<double> latency, x, angle;
  double previous_received = -1.0;
  for (const DeviceMeasurement& m : rig.received) {
    latency.push_back(m.sample.received - m.true_time_s);
    EXPECT_GE(m.sample.received, previous_received);  // in order, as over TCP
    previous_received = m.sample.received;
    x.push_back(m.sample.world_T_device.translation().x());
    angle.push_back(geometry::ToRotationVector(
                        geometry::RotationOf(m.true_world_T_device.inverse(Eigen::Isometry) *
                                             m.sample.world_T_device))
                        .x());
  }
  EXPECT_NEAR(std::accumulate(latency.begin(), latency.end(), 0.0) / latency.size(), 0.030, 0.001);
  EXPECT_NEAR(Stddev(latency), 0.005, 0.001);
  EXPECT_NEAR(Stddev(x), 0.0015, 0.0002);  // the robot stands still: jitter only
  EXPECT_NEAR(Stddev(angle), 0.002, 0.0003);
}

// The floor plane the app sends: exact without noise; with its noise (the default), an error
// that holds for floor_plane_period_s, tilts about the floor below the device, and has the σs
// asked for.
TEST(SimHoloLens, TheSentFloorPlaneIsExactOrHasAPiecewiseConstantError) {
  Rig exact(Noiseless());
  exact.pepper.Advance(1.0);
  ASSERT_FALSE(exact.received.empty());
  EXPECT_EQ(exact.received.back().floor_plane_world,
            Eigen::Vector4d(0.0, 0.0, 1.0, exact.hololens.Options().world_origin_height_m));
  SimHoloLensOptions o;
  EXPECT_EQ(o.floor_plane_normal_noise_rad, 0.003);
  EXPECT_EQ(o.floor_plane_height_noise_m, 0.003);
  o.floor_plane_period_s = 0.5;
  Rig noisy(o);
  noisy.pepper.Advance(200.0);
  std::vector<double> tilts, heights;
  Eigen::Vector4d previous = Eigen::Vector4d::Zero();
  std::size_t changes = 0;
  for (const DeviceMeasurement& m : noisy.received) {
    if (m.floor_plane_world == previous) continue;
    ++changes;
    previous = m.floor_plane_world;
    tilts.push_back(m.floor_plane_world.x());  // ≈ the tilt about y, radians
    // The floor below the device (z = -origin height) is within dz of the plane: the robot
    // stands still, so the device is where it was at the refit.
    Vector3d below = m.true_world_T_device.translation();
    below.z() = -o.world_origin_height_m;
    heights.push_back(m.floor_plane_world.head<3>().dot(below) + m.floor_plane_world[3]);
  }
  // Redrawn at the first pose 0.5 s after the last redraw: every 0.5 s plus up to 1/60 s.
  EXPECT_NEAR(static_cast<double>(changes), 200.0 / (0.5 + 1.0 / 120), 6.0);
  EXPECT_NEAR(Stddev(tilts), 0.003, 0.0005);
  EXPECT_NEAR(Stddev(heights), 0.003, 0.0005);
}

TEST(SimHoloLens, DriftGrowsWithTravelNotWithHeadShaking) {
  Rig shaking;
  shaking.pepper.AddStepListener([&](double t) {
    shaking.pepper.setAngles({"HeadYaw", "HeadPitch"},
                             {std::sin(2 * M_PI * 1.2 * t), 0.5 * std::sin(2 * M_PI * 1.5 * t)},
                             1.0);
  });
  shaking.pepper.Advance(20.0);
  EXPECT_LT(shaking.hololens.DriftPosition().norm(), 0.003);

  SimPepperOptions robot;
  robot.max_linear_speed = 0.5;
  Rig driving({}, robot);
  driving.pepper.moveTo(10.0, 0.0, 0.0);
  const double drift = driving.hololens.DriftPosition().norm();
  EXPECT_GT(drift, 0.05);  // about 1 % of 10 m (plus what the yaw walk bends)
  EXPECT_LT(drift, 0.14);
  // The yaw walks 0.1 deg per sqrt(m): sigma 0.3 deg after 10 m.
  EXPECT_GT(std::abs(driving.hololens.DriftYaw()), 1e-5);
  EXPECT_LT(std::abs(driving.hololens.DriftYaw()), 4.0 * 0.1 * M_PI / 180.0 * std::sqrt(10.0));
  EXPECT_LT(std::abs(shaking.hololens.DriftYaw()), 1e-3);
}

TEST(SimHoloLens, TrackingLossFreezesThePoseAndJumpsMoveIt) {
  SimHoloLensOptions options = Noiseless();
  options.losses = {{1.0, 1.5}};
  options.jumps = {{2.0, 0.3, -0.2, 0.0}};  // a turn would also rotate the travel after it
  Rig rig(options);
  rig.pepper.move(0.2, 0.0, 0.0);
  rig.pepper.Advance(3.0);
  int lost = 0;
  std::optional<Isometry3d> frozen;
  for (const DeviceMeasurement& m : rig.received) {
    if (m.true_time_s >= 1.0 && m.true_time_s < 1.5) {
      EXPECT_FALSE(m.sample.tracking_ok);
      if (frozen) {
        EXPECT_EQ(frozen->matrix(), m.sample.world_T_device.matrix());
      }
      frozen = m.sample.world_T_device;
      ++lost;
    } else {
      EXPECT_TRUE(m.sample.tracking_ok);
    }
  }
  EXPECT_NEAR(lost, 30, 1);
  const DeviceMeasurement& last = rig.received.back();
  const Vector3d offset =
      last.sample.world_T_device.translation() - last.true_world_T_device.translation();
  EXPECT_LT((offset - Vector3d(0.3, -0.2, 0.0)).norm(), 1e-9);
}

TEST(SimHoloLens, OptionsAreValidated) {
  SimHoloLensOptions options;
  options.rate_hz = 0.0;
  EXPECT_NE(options.Validate().message.find("rate_hz"), std::string::npos);
  options = {};
  options.losses = {{2.0, 1.0}};
  EXPECT_FALSE(options.Validate().ok);
  EXPECT_TRUE(SimHoloLensOptions{}.Validate().ok);
}

}  // namespace
}  // namespace holonav::sim
