// The on-line localization (method.md §1, §3): exactness without noise, the floor correction's
// bound, time alignment, health and bad input.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "geometry/rigid_transform.h"
#include "localization/floor_correction.h"
#include "localization/localizer.h"
#include "sdk/sim/sim_world.h"
#include "support/shake_stream.h"

namespace holonav::localization {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

sim::SimWorldOptions Noiseless() {
  sim::SimWorldOptions o;
  o.pepper.encoder_lag_s = 0.0;
  o.pepper.encoder_noise_rad = 0.0;
  o.pepper.encoder_bits = 24;
  o.pepper.sway_gain_s2 = 0.0;
  o.pepper.odom_slip_linear = o.pepper.odom_slip_angular = 0.0;
  o.hololens.latency_jitter_s = 0.0;
  o.hololens.position_noise_m = o.hololens.rotation_noise_rad = 0.0;
  o.hololens.drift_fraction = o.hololens.yaw_drift_rad_per_m = 0.0;
  o.hololens.map_T_world_planar = Vector3d(1.5, -0.5, 0.7);
  return o;
}

/// Localizer options for a world whose encoder lag is known (Noiseless(): none): the prior is
/// that lag, with a 1 ms σ.
LocalizerOptions KnownLag(double lag_s) {
  LocalizerOptions o;
  o.lag.prior_s = lag_s;
  o.lag.prior_sigma_s = 0.001;
  return o;
}

/// Runs a world with a localizer attached; `motion` is called every step; returns each pose with
/// the true foot at its instant.
struct Replay {
  std::vector<FootPose> poses;
  std::vector<Isometry3d> truth;
  std::vector<Isometry3d> true_world_T_device;
};

Replay Simulate(const sim::SimWorldOptions& options, Localizer& localizer, double seconds,
                const std::function<void(sim::SimWorld&, double)>& motion) {
  sim::SimWorld world(options);
  world.pepper.wakeUp();
  std::map<double, std::pair<Isometry3d, Isometry3d>> truth;
  world.hololens.SetListener([&](const sim::DeviceMeasurement& m) {
    truth[m.sample.stamp] = {m.true_map_T_foot, m.true_world_T_device};
    localizer.AddDeviceSample(m.sample);
  });
  double next = 0.0;
  world.pepper.AddStepListener([&](double now) {
    if (now + 1e-9 < next) return;
    next = now + 0.01;
    localizer.AddRobotSample({now, world.pepper.MeasuredHeadTFoot(), world.pepper.OdomTFoot()});
  });
  world.pepper.AddStepListener([&](double now) { motion(world, now); });
  Replay run;
  while (world.pepper.Now() < seconds) {
    world.pepper.Step();
    for (const FootPose& p : localizer.TakeReady()) {
      run.poses.push_back(p);
      run.truth.push_back(truth.at(p.device_stamp).first);
      run.true_world_T_device.push_back(truth.at(p.device_stamp).second);
    }
  }
  return run;
}

void SlowHeadTurn(sim::SimWorld& world, double now) {
  world.pepper.setAngles({"HeadYaw", "HeadPitch"},
                         {0.5 * std::sin(0.5 * now), 0.2 * std::sin(0.3 * now)}, 0.5);
}

TEST(Localizer, PerfectCalibrationAndNoNoiseGiveTheExactFoot) {
  const sim::SimWorldOptions options = Noiseless();
  for (bool floor : {false, true}) {
    LocalizerOptions o = KnownLag(0.0);
    o.floor_correction = floor;
    Localizer localizer(options.hololens.head_T_device, o);
    localizer.SetMapTWorld(options.hololens.MapTWorld());
    const Replay run = Simulate(options, localizer, 3.0, SlowHeadTurn);
    ASSERT_GT(run.poses.size(), 150u);
    for (std::size_t i = 0; i < run.poses.size(); ++i) {
      // The servo starts from rest with a velocity step that 10 ms linear interpolation cannot
      // follow; after 0.1 s the slow motion is interpolated exactly to ~1e-6.
      if (run.poses[i].robot_time < 0.1) continue;
      EXPECT_LT((run.poses[i].map_T_foot.translation() - run.truth[i].translation()).norm(), 1e-5)
          << i;
      EXPECT_NEAR(geometry::WrapAngle(run.poses[i].yaw - *geometry::YawOnFloor(run.truth[i])), 0.0,
                  1e-5);
      // ok once the clock offset rests on 30 stamps (half a second at 60 Hz), then always.
      if (run.poses[i].robot_time > 0.6) {
        EXPECT_EQ(run.poses[i].state, LocalizationState::kOk) << i << " " << run.poses[i].reason;
      } else if (run.poses[i].state != LocalizationState::kOk) {
        EXPECT_EQ(run.poses[i].reason, "clock offset: too few HoloLens stamps yet");
      }
      if (floor) {
        EXPECT_LT(run.poses[i].tilt_corrected_rad, 1e-5);
      }
    }
  }
}

TEST(Localizer, DrivingWithoutNoiseStaysExact) {
  const sim::SimWorldOptions options = Noiseless();
  Localizer localizer(options.hololens.head_T_device);
  localizer.SetMapTWorld(options.hololens.MapTWorld());
  const Replay run = Simulate(options, localizer, 4.0,
                              [](sim::SimWorld& w, double) { w.pepper.move(0.3, 0.1, 0.4); });
  ASSERT_GT(run.poses.size(), 200u);
  EXPECT_GT(run.truth.back().translation().norm(), 0.5);
  for (std::size_t i = 0; i < run.poses.size(); ++i) {
    EXPECT_LT((run.poses[i].map_T_foot.translation() - run.truth[i].translation()).norm(), 1e-4)
        << i;
  }
}

TEST(FloorCorrection, RemovesTiltErrorDownToTheHorizontalOffsetTimesTheYawError) {
  const sim::SimWorldOptions options = Noiseless();
  // A rotation error of the mount about the head origin (R_device_head wrong, the head's
  // position in the device frame right: the error §3 analyses), 0.036 rad.
  const Isometry3d wrong_mount =
      geometry::MakeTransform(Vector3d::Zero(),
                              geometry::FromRotationVector(Vector3d(0.03, -0.02, 0.01))) *
      options.hololens.head_T_device;
  for (bool floor : {false, true}) {
    LocalizerOptions o = KnownLag(0.0);
    o.floor_correction = floor;
    Localizer localizer(wrong_mount, o);
    localizer.SetMapTWorld(options.hololens.MapTWorld());
    const Replay run = Simulate(options, localizer, 2.0, SlowHeadTurn);
    double worst_uncorrected = 0.0;
    for (std::size_t i = 0; i < run.poses.size(); ++i) {
      const double error =
          (run.poses[i].map_T_foot.translation() - run.truth[i].translation()).head<2>().norm();
      if (!floor) {
        worst_uncorrected = std::max(worst_uncorrected, error);
        continue;
      }
      // §3: after the correction the error is R_add R_err m - m: |m| times the yaw error left,
      // m the horizontal part of the device-to-foot vector.
      const Vector3d b = run.truth[i].translation() -
                         (options.hololens.MapTWorld() * run.true_world_T_device[i]).translation();
      const double m = b.head<2>().norm();
      const double yaw_error =
          std::abs(geometry::WrapAngle(run.poses[i].yaw - *geometry::YawOnFloor(run.truth[i])));
      EXPECT_LE(error, m * yaw_error * 1.05 + 1e-5) << i;
      EXPECT_GT(run.poses[i].tilt_corrected_rad, 0.01);
    }
    if (!floor) {
      EXPECT_GT(worst_uncorrected, 0.02);  // the tilt error over ~1.1 m
    }
  }
}

TEST(FloorCorrection, GuardedWhenTheNormalsAgreeOrOppose) {
  const Isometry3d device_T_head = geometry::RotationX(0.3) * geometry::Translation(0.1, 0.0, 0.0);
  const Isometry3d head_T_foot = geometry::Translation(0.0, 0.0, -1.0);
  const Vector3d predicted = device_T_head.rotation() * head_T_foot.rotation() * Vector3d::UnitZ();
  const Isometry3d same = FloorCorrectedDeviceTFoot(device_T_head, head_T_foot, predicted);
  EXPECT_TRUE(same.matrix().allFinite());
  EXPECT_LT((same.matrix() - (device_T_head * head_T_foot).matrix()).norm(), 1e-12);
  EXPECT_EQ(FloorCorrectionAngle(device_T_head, head_T_foot, predicted), 0.0);
  EXPECT_TRUE(
      FloorCorrectedDeviceTFoot(device_T_head, head_T_foot, -predicted).matrix().allFinite());
  // A pivot at the head gives the paper's formula.
  const Vector3d up = geometry::RotationY(0.05).rotation() * predicted;
  const Vector3d head_in_foot = head_T_foot.inverse(Eigen::Isometry).translation();
  EXPECT_LT((FloorCorrectedDeviceTFoot(device_T_head, head_T_foot, up, head_in_foot).matrix() -
             FloorCorrectedDeviceTFoot(device_T_head, head_T_foot, up).matrix())
                .norm(),
            1e-12);
}

TEST(TimeAlignment, KnownClockOffsetWithin2msDespiteJitterAndLatePackets) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> jitter(0.0, 0.005);
  std::bernoulli_distribution late(0.05);
  ClockOffsetEstimator estimator;  // nominal latency 30 ms
  const double offset = 1234.567;
  for (int i = 0; i < 600; ++i) {
    const double t = 0.0166 * i;
    const double latency = std::max(0.001, 0.030 + jitter(rng)) + (late(rng) ? 0.2 : 0.0);
    estimator.Add(t + offset, t + latency);
  }
  ASSERT_TRUE(estimator.Offset().has_value());
  EXPECT_NEAR(*estimator.Offset(), offset, 0.002);
  EXPECT_NEAR(estimator.ToRobotTime(offset + 5.0), 5.0, 0.002);
}

TEST(TimeAlignment, KnownEncoderLagWithin5ms) {
  for (double lag : {0.04, 0.08}) {
    sim::SimWorldOptions options;
    options.SetSeed(4);
    options.pepper.encoder_lag_s = lag;
    Localizer localizer(options.hololens.head_T_device);
    const Replay run = Simulate(options, localizer, 6.0, [](sim::SimWorld& w, double t) {
      w.pepper.setAngles({"HeadYaw", "HeadPitch"},
                         {std::sin(2 * M_PI * 1.2 * t), 0.5 * std::sin(2 * M_PI * 1.5 * t)}, 1.0);
    });
    ASSERT_TRUE(localizer.EncoderLag().has_value());
    EXPECT_NEAR(*localizer.EncoderLag(), lag, 0.005);
    ASSERT_TRUE(localizer.ClockOffset().has_value());
    EXPECT_NEAR(*localizer.ClockOffset(), options.hololens.clock_offset_s, 0.002);
  }
}

TEST(Health, StaleLostAndJumpChangeTheState) {
  sim::SimWorldOptions options;
  options.SetSeed(5);
  options.hololens.losses = {{2.0, 2.5}};
  options.hololens.jumps = {{3.5, 0.4, 0.0, 0.0}};
  // A robot whose calibration measured its lag (the head settles into its posture after
  // wakeUp, slowly enough for a known lag, too fast for the nominal prior's ±120 ms).
  Localizer localizer(options.hololens.head_T_device, KnownLag(options.pepper.encoder_lag_s));
  EXPECT_EQ(localizer.HealthAt(0.0).state, LocalizationState::kInitializing);
  const Replay run = Simulate(options, localizer, 5.0, [](sim::SimWorld&, double) {});
  bool lost = false, suspect = false;
  for (std::size_t i = 0; i < run.poses.size(); ++i) {
    const FootPose& p = run.poses[i];
    // The clock mapping is within 2 ms once a few stamps arrived.
    if (p.robot_time > 0.5) {
      EXPECT_NEAR(p.robot_time, p.device_stamp - options.hololens.clock_offset_s, 0.002);
    }
    if (p.robot_time >= 2.01 && p.robot_time < 2.49) {  // margins: steps land on either side of 2.0
      EXPECT_EQ(p.state, LocalizationState::kLost) << p.robot_time;
      EXPECT_EQ(p.reason, "HoloLens tracking lost");
      lost = true;
    }
    if (p.robot_time > 3.52 && p.robot_time < 4.4) {
      EXPECT_EQ(p.state, LocalizationState::kSuspect) << p.robot_time;
      EXPECT_NE(p.reason.find("jump of 0.40 m"), std::string::npos) << p.reason;
      suspect = true;
    }
    if (p.robot_time > 1.0 && p.robot_time < 1.9) {
      EXPECT_EQ(p.state, LocalizationState::kOk) << p.robot_time << " " << p.reason;
    }
    if (p.robot_time > 4.6) {
      EXPECT_EQ(p.state, LocalizationState::kOk) << p.robot_time;
    }
  }
  EXPECT_TRUE(lost);
  EXPECT_TRUE(suspect);
  EXPECT_EQ(localizer.Counters().jumps, 1u);
  // The device goes silent: stale within 200 ms.
  // The simulation ran to 5 s with the device streaming to the end (poses come out later than
  // their device samples arrived: by the encoder lag and kSpeedSpan).
  const double last = 5.0;
  EXPECT_EQ(localizer.HealthAt(last + 0.1).state, LocalizationState::kOk);
  const auto stale = localizer.HealthAt(last + 0.25);
  EXPECT_EQ(stale.state, LocalizationState::kLost);
  EXPECT_NE(stale.reason.find("stale: no HoloLens pose for"), std::string::npos);
}

TEST(Localizer, OutOfOrderAndDuplicateStampsAreHandled) {
  Localizer localizer(Isometry3d::Identity());
  auto device = [](double stamp, double received) {
    DeviceSample d;
    d.stamp = stamp;
    d.received = received;
    d.world_T_device = geometry::Translation(stamp * 0.1, 0.0, 1.0);
    return d;
  };
  for (int i = 0; i <= 100; ++i) {
    localizer.AddRobotSample({0.01 * i, geometry::Translation(0, 0, -1.0), Isometry3d::Identity()});
  }
  localizer.AddRobotSample(
      {0.5, geometry::Translation(0, 0, -1.0), Isometry3d::Identity()});  // duplicate
  localizer.AddRobotSample(
      {0.505, geometry::Translation(0, 0, -1.0), Isometry3d::Identity()});  // late: kept
  localizer.AddDeviceSample(device(100.20, 0.23));
  localizer.AddDeviceSample(device(100.20, 0.24));  // duplicate
  localizer.AddDeviceSample(device(100.10, 0.25));  // out of order
  localizer.AddDeviceSample(device(100.30, 0.33));
  const auto poses = localizer.TakeReady();
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_LT(poses[0].device_stamp, poses[1].device_stamp);
  EXPECT_EQ(localizer.Counters().duplicates, 2u);
  EXPECT_EQ(localizer.Counters().out_of_order, 2u);
}

TEST(Localizer, WaitsForRobotDataInsteadOfUsingTheLatest) {
  Localizer localizer(Isometry3d::Identity(), KnownLag(0.0));
  localizer.AddRobotSample({0.0, geometry::Translation(0, 0, -1.0), Isometry3d::Identity()});
  DeviceSample d;
  d.stamp = 10.05;  // maps to robot time 0.05 (received 0.08, nominal latency 0.03)
  d.received = 0.08;
  d.world_T_device = geometry::Translation(0.0, 0.0, 1.0);
  localizer.AddDeviceSample(d);
  EXPECT_TRUE(localizer.TakeReady().empty());  // robot data reaches only t = 0
  localizer.AddRobotSample({0.1, geometry::Translation(0.2, 0, -1.0), Isometry3d::Identity()});
  // ... and until they reach kSpeedSpan past it (the start-up check's head speed).
  EXPECT_TRUE(localizer.TakeReady().empty());
  localizer.AddRobotSample({0.2, geometry::Translation(0.4, 0, -1.0), Isometry3d::Identity()});
  const auto poses = localizer.TakeReady();
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_NEAR(poses[0].robot_time, 0.05, 1e-9);
  EXPECT_NEAR(poses[0].x, 0.1, 1e-9);  // interpolated halfway, not the latest (0.4)
}

TEST(Localizer, ReportsTheDistanceFromTheAnchor) {
  LocalizerOptions o;
  Localizer localizer(Isometry3d::Identity(), o);
  localizer.SetMapTWorld(Isometry3d::Identity(), Vector3d(1.0, 1.0, 0.0));
  DeviceSample d;
  d.stamp = 1.0;
  d.received = 1.0;
  d.world_T_device = geometry::Translation(4.0, 5.0, 1.3);
  localizer.AddDeviceSample(d);
  EXPECT_NEAR(localizer.DistanceFromAnchor(), 5.0, 1e-12);
  EXPECT_TRUE(localizer.NeedsReanchor());
  o.reanchor_distance_m = -1.0;
  EXPECT_FALSE(o.Validate().ok);
}

// Issue 16, start-up: on shakes made without the simulator with a lag the localizer is not told
// (its nominal prior is 60 ± 40 ms), a pose labelled ok is right from the first, and most are ok
// after 5 s.
TEST(StartUp, OkPosesAreRightWhateverTheLagOnStreamsMadeWithoutTheSimulator) {
  for (double lag : {0.04, 0.1}) {
    for (std::uint64_t seed : {1u, 2u}) {
      testing::ShakeStreamOptions o;
      o.encoder_lag_s = lag;
      o.seed = seed;
      o.seconds = 12.0;
      const testing::ShakeScore score =
          testing::LocalizeShake(testing::MakeShakeStream(o), LocalizerOptions{});
      std::size_t late = 0, late_ok = 0, early_wrong = 0;
      for (std::size_t i = 0; i < score.state.size(); ++i) {
        const bool ok = score.state[i] == LocalizationState::kOk;
        if (ok) {
          EXPECT_LT(score.position_m[i], 0.02) << "lag " << lag << " t " << score.robot_time[i];
          EXPECT_LT(score.heading_rad[i], 2.0 * M_PI / 180) << "lag " << lag;
        } else if (score.position_m[i] > 0.02 || score.heading_rad[i] > 2.0 * M_PI / 180) {
          ++early_wrong;
        }
        if (score.robot_time[i] > 5.0) {
          ++late;
          late_ok += ok ? 1 : 0;
        }
      }
      EXPECT_GE(late_ok, 0.85 * late) << "lag " << lag << " seed " << seed;
      // The lag is measured against the clock mapping, which assumes 30 ms of transport where
      // the stream has 45: 15 ms less than the encoders' own.
      ASSERT_TRUE(score.lag_s.has_value());
      EXPECT_NEAR(*score.lag_s, lag - (o.latency_s - 0.030), 0.005);
      // The test can fail: before the lag is measured the shake does make wrong poses.
      EXPECT_GT(early_wrong, 0u) << "lag " << lag;
    }
  }
}

// A still head needs no lag: ok as soon as the clock is backed, on the nominal prior alone
// (60 ± 40 ms); a head turning too slowly for the lag to be measured waits on the same prior.
TEST(StartUp, AStillHeadIsOkOnThePriorAndATurningOneWaits) {
  testing::ShakeStreamOptions still;
  still.shake_scale = 0.0;
  // 1 mrad per reading (Pepper's 12-bit encoders quantise at 1.5 mrad): at the generator's
  // pessimistic 2 mrad, the noise passes for a head turning at 0.1 rad/s and 2 % of the poses
  // wait on the wide prior.
  still.encoder_noise_rad = 0.001;
  still.seconds = 3.0;
  const auto at_rest = testing::LocalizeShake(testing::MakeShakeStream(still), LocalizerOptions{});
  ASSERT_GT(at_rest.state.size(), 100u);
  for (std::size_t i = 0; i < at_rest.state.size(); ++i) {
    if (at_rest.robot_time[i] > 0.8) {
      EXPECT_EQ(at_rest.state[i], LocalizationState::kOk) << i;
    }
  }
  EXPECT_EQ(at_rest.lag_measurements, 0u);
  testing::ShakeStreamOptions turning;
  turning.shake_scale = 0.3;  // RMS speed below what the lag estimator needs
  turning.seconds = 3.0;
  const auto moving = testing::LocalizeShake(testing::MakeShakeStream(turning), LocalizerOptions{});
  ASSERT_GT(moving.state.size(), 100u);
  std::size_t ok = 0;
  for (auto state : moving.state) ok += state == LocalizationState::kOk ? 1 : 0;
  EXPECT_EQ(moving.lag_measurements, 0u);
  EXPECT_LT(ok, moving.state.size() / 10);
}

// A window's σ must cover its error. On shake_stream's random sines the residual of the delay
// fit is correlated over tenths of a second; with the white-noise formula alone (the first
// window counted whole) the first window of 90 streams was up to 3.6σ off, with the Newey-West
// term at most 2.5σ (median 0.8σ).
TEST(TimeAlignment, TheFirstWindowsSigmaCoversItsErrorWhenTheResidualIsNotWhite) {
  std::vector<double> z;
  for (double lag : {0.04, 0.07, 0.1}) {
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      testing::ShakeStreamOptions o;
      o.encoder_lag_s = lag;
      o.seed = seed;
      o.seconds = 15.0;
      const auto score = testing::LocalizeShake(testing::MakeShakeStream(o), LocalizerOptions{});
      ASSERT_TRUE(score.first_window_lag_s.has_value()) << "lag " << lag << " seed " << seed;
      // Against the clock mapping, which assumes 30 ms of transport where the stream has 45.
      const double truth = lag - (o.latency_s - 0.030);
      z.push_back(std::abs(*score.first_window_lag_s - truth) / score.first_window_sigma_s);
      EXPECT_LT(z.back(), 3.0) << "lag " << lag << " seed " << seed << ": "
                               << 1000 * *score.first_window_lag_s << " ms, sigma "
                               << 1000 * score.first_window_sigma_s;
    }
  }
  // Not so wide that it says nothing: about what a normal's |z| gives (median 0.67).
  std::sort(z.begin(), z.end());
  EXPECT_GT(z[z.size() / 2], 0.3);
}

// A Wi-Fi transport longer than the clock mapping's nominal 30 ms by more than the encoders'
// own lag makes the lag the localizer measures negative (it is against the mapping): 40 ms of
// encoder lag and 100 ms of transport read -30 ms. The search range covers it (with the range
// starting at 0, as before: 47-76 of 377 poses ok after 5 s, and ok poses up to 2.1 deg off).
TEST(TimeAlignment, ATransportLongerThanNominalMakesTheLagNegativeAndItIsMeasured) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    testing::ShakeStreamOptions o;
    o.encoder_lag_s = 0.04;
    o.latency_s = 0.100;
    o.latency_jitter_s = 0.02;
    o.seed = seed;
    o.seconds = 15.0;
    const auto score = testing::LocalizeShake(testing::MakeShakeStream(o), LocalizerOptions{});
    ASSERT_TRUE(score.lag_s.has_value()) << "seed " << seed;
    EXPECT_GT(score.lag_measurements, 3u) << "seed " << seed;
    EXPECT_NEAR(*score.lag_s, o.encoder_lag_s - (o.latency_s - 0.030), 0.005) << "seed " << seed;
    std::size_t late = 0, late_ok = 0;
    for (std::size_t i = 0; i < score.state.size(); ++i) {
      if (score.state[i] == LocalizationState::kOk) {
        EXPECT_LT(score.position_m[i], 0.02) << "seed " << seed << " t " << score.robot_time[i];
        EXPECT_LT(score.heading_rad[i], 2.0 * M_PI / 180) << "seed " << seed;
      }
      if (score.robot_time[i] > 5.0) {
        ++late;
        late_ok += score.state[i] == LocalizationState::kOk ? 1 : 0;
      }
    }
    EXPECT_GE(late_ok, 0.85 * late) << "seed " << seed;
  }
}

// Before a lag window is measured the lag is the prior's (here 0 ± 40 ms, the encoders 85 ms
// behind the clock mapping): at the end of a swing the head is still for an instant, but a
// pose there is off by how far the head moves in the lag's error, which first order (3σ times
// the speed now) calls zero. On 20 seeds, first order let 7 of 17 such poses through as ok, up
// to 5.6 deg off.
TEST(StartUp, AHeadAtTheEndOfASwingWaitsWhileTheLagIsUncertain) {
  std::size_t poses = 0;
  for (const double scale : {1.0, 1.3}) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      testing::ShakeStreamOptions o;
      o.encoder_lag_s = 0.1;
      o.seed = seed;
      o.seconds = 3.0;  // before the first window
      o.shake_scale = scale;
      LocalizerOptions options;
      options.lag.prior_s = 0.0;
      const auto score = testing::LocalizeShake(testing::MakeShakeStream(o), options);
      poses += score.state.size();
      for (std::size_t i = 0; i < score.state.size(); ++i) {
        if (score.state[i] != LocalizationState::kOk) continue;
        EXPECT_LT(score.heading_rad[i], 2.0 * M_PI / 180)
            << "seed " << seed << " t " << score.robot_time[i];
        EXPECT_LT(score.position_m[i], 0.02) << "seed " << seed << " t " << score.robot_time[i];
      }
    }
  }
  EXPECT_GT(poses, 2000u);
}

}  // namespace
}  // namespace holonav::localization
