// The off-line calibration (method.md §2): exact recovery without noise, the named degenerate
// cases, the linear initial values, the refinement, outliers and the continuous-stream path.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "behavior/calibration_motions.h"
#include "calibration/calibrate.h"
#include "calibration/hand_eye_streams.h"
#include "calibration/noise_estimate.h"
#include "geometry/rigid_transform.h"
#include "sdk/sim/sim_world.h"
#include "support/hand_eye_log.h"

namespace holonav::calibration {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using geometry::FromRotationVector;
using geometry::MakeTransform;

Isometry3d RandomPose(std::mt19937_64& rng, double translation = 0.2) {
  std::normal_distribution<double> n(0.0, 1.0);
  return MakeTransform(translation * Vector3d(n(rng), n(rng), n(rng)),
                       Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized());
}

double TranslationError(const Isometry3d& a, const Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}
double RotationError(const Isometry3d& a, const Isometry3d& b) {
  return geometry::AngleBetween(geometry::RotationOf(a), geometry::RotationOf(b));
}

/// A noiseless log: the head turns about the given axes (head frame) from a fixed base pose;
/// the device is at head_T_device; the foot 1 m below the head.
CalibrationLog NoiselessLog(const Isometry3d& X, const std::vector<Vector3d>& rotations,
                            const Isometry3d& world_T_odom, bool with_floor = false) {
  CalibrationLog log;
  Isometry3d odom_T_head = geometry::Translation(0.0, 0.0, 1.0);
  for (std::size_t i = 0; i <= rotations.size(); ++i) {
    if (i > 0)
      odom_T_head =
          odom_T_head * MakeTransform(Vector3d::Zero(), FromRotationVector(rotations[i - 1]));
    Station s;
    s.odom_T_head = odom_T_head;
    s.world_T_device = world_T_odom * odom_T_head * X;
    s.head_T_foot = odom_T_head.inverse(Eigen::Isometry);  // the foot at the odom origin
    if (with_floor) {
      const Isometry3d odom_T_device = odom_T_head * X;
      s.floor = FloorSample{odom_T_device.translation().z(),
                            odom_T_device.rotation().transpose() * Vector3d::UnitZ()};
    }
    log.stations.push_back(s);
    if (i > 0) log.transitions.push_back({i - 1, i, TransitionKind::kRotation});
  }
  return log;
}

TEST(TwoRotation, NoiselessDataRecoversARandomMountExactly) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Isometry3d X = RandomPose(rng);
    const CalibrationLog log = NoiselessLog(
        X, {{0, 0, 0.7}, {0, 0, -1.4}, {0, -0.35, 0}, {0, 0.35, 0}}, RandomPose(rng, 2.0));
    // Station formulation (the base does not move) and transition formulation.
    const CalibrationOutcome stations = Calibrate(log, Method::kTwoRotation);
    ASSERT_TRUE(stations.ok()) << stations.message;
    EXPECT_TRUE(stations.result->station_formulation);
    EXPECT_LT(TranslationError(stations.result->head_T_device, X), 1e-9);
    EXPECT_LT(RotationError(stations.result->head_T_device, X), 1e-9);
    auto pairs = PairsFromLog(log);
    ASSERT_TRUE(pairs.ok());
    const CalibrationOutcome transitions = SolveTwoRotation(*pairs);
    ASSERT_TRUE(transitions.ok()) << transitions.message;
    EXPECT_LT(TranslationError(transitions.result->head_T_device, X), 1e-9);
    EXPECT_LT(RotationError(transitions.result->head_T_device, X), 1e-9);
    EXPECT_LT(TranslationError(LinearTwoRotation(*pairs), X), 1e-9);  // the linear value too
  }
}

TEST(Horizontal, NoiselessDataRecoversARandomMountExactly) {
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 20; ++trial) {
    // A random mount that keeps the device roughly upright on a horizontal robot.
    const Isometry3d X = MakeTransform(
        Vector3d(0.1, 0.03, 0.13) + 0.05 * RandomPose(rng).translation(),
        FromRotationVector(Vector3d(0.2, -0.3, 1.0) + 0.2 * RandomPose(rng).translation()));
    // Spin, spin, drive, drive: the base moves; the head is 1 m above the foot, offset 4 cm.
    CalibrationLog log;
    const Isometry3d foot_T_head = geometry::Translation(-0.038, 0.0, 0.99);
    const Isometry3d world_T_odom = geometry::FromPlanar(1.0, -2.0, 0.3);
    Isometry3d odom_T_foot = Isometry3d::Identity();
    const std::vector<std::pair<double, double>> moves = {
        {0, 0}, {0, 1.5}, {0, 1.5}, {0.5, 0}, {0.5, 0}};
    for (std::size_t i = 0; i < moves.size(); ++i) {
      odom_T_foot = odom_T_foot * geometry::FromPlanar(moves[i].first, 0.0, moves[i].second);
      Station s;
      s.odom_T_head = odom_T_foot * foot_T_head;
      s.world_T_device = world_T_odom * s.odom_T_head * X;
      s.head_T_foot = foot_T_head.inverse(Eigen::Isometry);
      const Isometry3d odom_T_device = s.odom_T_head * X;
      s.floor = FloorSample{odom_T_device.translation().z(),
                            odom_T_device.rotation().transpose() * Vector3d::UnitZ()};
      log.stations.push_back(s);
      if (i > 0) log.transitions.push_back({i - 1, i, TransitionKind::kAny});
    }
    const CalibrationOutcome outcome = Calibrate(log, Method::kAuto);
    ASSERT_TRUE(outcome.ok()) << outcome.message;
    EXPECT_EQ(outcome.result->method, Method::kHorizontal);
    EXPECT_LT(TranslationError(outcome.result->head_T_device, X), 1e-9);
    EXPECT_LT(RotationError(outcome.result->head_T_device, X), 1e-9);
    EXPECT_LT(TranslationError(outcome.result->linear_head_T_device, X), 1e-9);
    EXPECT_LT(RotationError(outcome.result->linear_head_T_device, X), 1e-9);
  }
}

TEST(Observability, ParallelAxesWithoutHeightNameTheFreeParameters) {
  std::mt19937_64 rng(7);
  const Isometry3d X = RandomPose(rng);
  const CalibrationLog log =
      NoiselessLog(X, {{0, 0, 0.7}, {0, 0, -1.4}, {0, 0, 0.5}}, Isometry3d::Identity());
  const CalibrationOutcome outcome = Calibrate(log, Method::kAuto);
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.failure, FailureKind::kDegenerate);
  EXPECT_NE(outcome.message.find("z translation unobservable: all rotation axes are parallel"),
            std::string::npos)
      << outcome.message;
  EXPECT_NE(outcome.message.find("add a floor height sample or a rotation about another axis"),
            std::string::npos);
  const CalibrationOutcome two = Calibrate(log, Method::kTwoRotation);
  EXPECT_EQ(two.failure, FailureKind::kDegenerate);
  EXPECT_NE(two.message.find("rotation about z and z translation unobservable"), std::string::npos)
      << two.message;
}

TEST(Observability, SmallRotationsAndSingleTransitionsAreRefused) {
  std::mt19937_64 rng(8);
  const Isometry3d X = RandomPose(rng);
  CalibrationLog small_log = NoiselessLog(X, {{0, 0, 0.05}, {0, 0.06, 0}}, Isometry3d::Identity());
  for (auto& t : small_log.transitions) t.kind = TransitionKind::kAny;  // a log may not say
  const CalibrationOutcome small = Calibrate(small_log, Method::kAuto);
  EXPECT_EQ(small.failure, FailureKind::kDegenerate);
  EXPECT_NE(small.message.find("no transition turns the head by 0.1 rad or more"),
            std::string::npos)
      << small.message;
  const CalibrationOutcome single =
      Calibrate(NoiselessLog(X, {{0, 0, 0.7}}, Isometry3d::Identity()), Method::kAuto);
  EXPECT_EQ(single.failure, FailureKind::kDegenerate);
  EXPECT_NE(single.message.find("only 1 transition"), std::string::npos) << single.message;
  CalibrationLog one_station = NoiselessLog(X, {}, Isometry3d::Identity());
  const CalibrationOutcome invalid = Calibrate(one_station, Method::kAuto);
  EXPECT_EQ(invalid.failure, FailureKind::kInvalidInput);
  EXPECT_NE(invalid.message.find("stations"), std::string::npos);
}

TEST(Observability, HorizontalNeedsADriveAndAHeight) {
  std::mt19937_64 rng(9);
  const Isometry3d X = RandomPose(rng);
  // Spins only, with floor samples: the yaw of the mount stays free.
  const CalibrationLog spins =
      NoiselessLog(X, {{0, 0, 1.5}, {0, 0, 1.5}}, Isometry3d::Identity(), true);
  const CalibrationOutcome outcome = Calibrate(spins, Method::kHorizontal);
  EXPECT_EQ(outcome.failure, FailureKind::kDegenerate);
  EXPECT_NE(outcome.message.find("rotation about z unobservable: no translation-only transition"),
            std::string::npos)
      << outcome.message;
}

TEST(Observability, LoggedKindMustMatchTheData) {
  std::mt19937_64 rng(10);
  CalibrationLog log =
      NoiselessLog(RandomPose(rng), {{0, 0, 0.7}, {0, 0.5, 0}}, Isometry3d::Identity());
  log.transitions[1].kind = TransitionKind::kTranslation;
  const CalibrationOutcome outcome = Calibrate(log, Method::kAuto);
  EXPECT_EQ(outcome.failure, FailureKind::kInvalidInput);
  EXPECT_NE(outcome.message.find("transitions[1]: logged as \"translation\" but the head turned"),
            std::string::npos);
}

sim::SimWorldOptions Seeded(std::uint64_t seed) {
  sim::SimWorldOptions options;
  options.SetSeed(seed);
  return options;
}

CalibrationLog SimulatedLog(sim::SimWorldOptions options, bool horizontal) {
  sim::SimWorld world(options);
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
  auto log = horizontal ? motions.RunHorizontal(nullptr, nullptr)
                        : motions.RunTwoRotation(nullptr, nullptr);
  EXPECT_TRUE(log.ok()) << log.error();
  return *log;
}

TEST(Horizontal, LinearInitialValueAloneLandsWithinAFewMmAndMrad) {
  for (std::uint64_t seed = 20; seed < 25; ++seed) {
    sim::SimWorldOptions options = Seeded(seed);
    options.hololens.drift_fraction = 0.0;  // drift limits the yaw (docs/benchmarks.md)
    const CalibrationLog log = SimulatedLog(options, true);
    auto pairs = PairsFromLog(log);
    ASSERT_TRUE(pairs.ok()) << pairs.error();
    const Isometry3d linear = LinearHorizontal(*pairs, HeightSamplesFromLog(log));
    const Isometry3d X = options.hololens.head_T_device;
    EXPECT_LT(TranslationError(linear, X), 0.004) << seed;
    EXPECT_LT(RotationError(linear, X), 0.003) << seed;
    // With the default 1 % drift the same still holds to ~10 mrad.
    const CalibrationLog drifting = SimulatedLog(Seeded(seed), true);
    const Isometry3d linear_drifting =
        LinearHorizontal(*PairsFromLog(drifting), HeightSamplesFromLog(drifting));
    EXPECT_LT(TranslationError(linear_drifting, X), 0.005) << seed;
    EXPECT_LT(RotationError(linear_drifting, X), 0.012) << seed;
  }
}

TEST(Refinement, OnlyImprovesTheCostAndReportsUncertainty) {
  for (std::uint64_t seed = 30; seed < 36; ++seed) {
    for (bool horizontal : {false, true}) {
      const sim::SimWorldOptions options = Seeded(seed);
      const CalibrationOutcome outcome =
          Calibrate(SimulatedLog(options, horizontal), Method::kAuto);
      ASSERT_TRUE(outcome.ok()) << outcome.message;
      const CalibrationResult& r = *outcome.result;
      EXPECT_EQ(r.method, horizontal ? Method::kHorizontal : Method::kTwoRotation);
      EXPECT_LE(r.final_cost, r.initial_cost * (1 + 1e-12));
      for (int i = 0; i < 3; ++i) {
        EXPECT_GT(r.stddev_translation_m[i], 1e-6);
        EXPECT_LT(r.stddev_translation_m[i], 0.005);
        EXPECT_GT(r.stddev_rotation_rad[i], 1e-6);
        EXPECT_LT(r.stddev_rotation_rad[i], 0.01);
      }
      EXPECT_FALSE(r.residual_rms.empty());
      const Isometry3d X = options.hololens.head_T_device;
      EXPECT_LT(TranslationError(r.head_T_device, X), horizontal ? 0.004 : 0.002);
      EXPECT_LT(RotationError(r.head_T_device, X), horizontal ? 0.012 : 0.003);
    }
  }
}

TEST(Refinement, FlagsAnOutlierTransition) {
  std::mt19937_64 rng(11);
  const Isometry3d X = RandomPose(rng);
  std::vector<Vector3d> turns;
  for (int i = 0; i < 8; ++i)
    turns.push_back(i % 2 ? Vector3d(0, 0.4 * (i % 4 == 1 ? 1 : -1), 0)
                          : Vector3d(0, 0, 0.7 * (i % 4 ? -1 : 1)));
  CalibrationLog log = NoiselessLog(X, turns, Isometry3d::Identity());
  // Small noise everywhere, one station's device pose badly off (a SLAM glitch).
  std::normal_distribution<double> n(0.0, 1.0);
  for (auto& s : log.stations) {
    s.world_T_device.translation() += 0.0002 * Vector3d(n(rng), n(rng), n(rng));
  }
  log.stations[4].world_T_device.translation() += Vector3d(0.02, -0.01, 0.0);
  // The station view flags the station; the transition view flags the two transitions using it.
  const CalibrationOutcome stations = Calibrate(log, Method::kTwoRotation);
  ASSERT_TRUE(stations.ok()) << stations.message;
  EXPECT_EQ(stations.result->outlier_stations, std::vector<std::size_t>({4}));
  const CalibrationOutcome transitions = SolveTwoRotation(*PairsFromLog(log));
  ASSERT_TRUE(transitions.ok());
  EXPECT_EQ(transitions.result->outliers, std::vector<std::size_t>({3, 4}));
  // The robust loss keeps the estimate close despite the glitch.
  EXPECT_LT(TranslationError(stations.result->head_T_device, X), 0.003);
}

/// Smooth random motion: a sum of sinusoids per rotation axis and position axis.
PoseStream SyntheticHand(double t0, double seconds, double rate, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double freq[6], phase[6], amp[6];
  for (int k = 0; k < 6; ++k) {
    freq[k] = 0.2 + 0.6 * u(rng);
    phase[k] = 6.28 * u(rng);
    amp[k] = k < 3 ? 0.8 : 0.3;
  }
  PoseStream s;
  for (double t = 0.0; t <= seconds; t += 1.0 / rate) {
    Vector3d r, p;
    for (int k = 0; k < 3; ++k) {
      r[k] = amp[k] * std::sin(2 * M_PI * freq[k] * t + phase[k]);
      p[k] = amp[3 + k] * std::sin(2 * M_PI * freq[3 + k] * t + phase[3 + k]);
    }
    s.push_back({t0 + t, MakeTransform(p, FromRotationVector(r))});
  }
  return s;
}

TEST(Streams, RecoverAKnownTimeOffsetAndTheMount) {
  std::mt19937_64 rng(12);
  const Isometry3d X = RandomPose(rng, 0.1);
  const Isometry3d world_T_base = RandomPose(rng, 1.0);
  const PoseStream hand = SyntheticHand(100.0, 40.0, 100.0, rng);
  // The eye at 30 Hz on a clock 2.3456 s ahead, with pose noise.
  const double offset = 2.3456;
  std::normal_distribution<double> n(0.0, 1.0);
  PoseStream eye;
  for (double t = 100.05; t < 139.9; t += 1.0 / 30.0) {
    const Isometry3d base_T_hand = *PoseAt(hand, t, 1.0);
    Isometry3d world_T_eye = world_T_base * base_T_hand * X;
    world_T_eye.translation() += 0.0005 * Vector3d(n(rng), n(rng), n(rng));
    world_T_eye.linear() =
        world_T_eye.rotation() *
        FromRotationVector(0.001 * Vector3d(n(rng), n(rng), n(rng))).toRotationMatrix();
    eye.push_back({t + offset, world_T_eye});
  }
  auto estimated = EstimateTimeOffset(hand, eye);
  ASSERT_TRUE(estimated.ok()) << estimated.error();
  EXPECT_NEAR(estimated->offset_s, offset, 0.002);
  EXPECT_GT(estimated->correlation, 0.9);

  const StreamCalibration result = CalibrateFromStreams(hand, eye);
  ASSERT_TRUE(result.calibration.ok()) << result.calibration.message;
  EXPECT_EQ(result.eye_convention, EyeConvention::kEyeInWorld);
  EXPECT_LT(TranslationError(result.calibration.result->head_T_device, X), 0.002);
  EXPECT_LT(RotationError(result.calibration.result->head_T_device, X), 0.002);

  // The same eye reported as the target in the eye (a camera tracking a marker).
  PoseStream inverted = eye;
  for (auto& p : inverted) p.pose = p.pose.inverse(Eigen::Isometry);
  const StreamCalibration from_inverted = CalibrateFromStreams(hand, inverted);
  ASSERT_TRUE(from_inverted.calibration.ok()) << from_inverted.calibration.message;
  EXPECT_EQ(from_inverted.eye_convention, EyeConvention::kTargetInEye);
  // Inverting turns the 1 mrad rotation noise into ~1-2 mm of translation noise (the world
  // origin is 1-2 m away), hence the looser bound.
  EXPECT_LT(TranslationError(from_inverted.calibration.result->head_T_device, X), 0.005);
  EXPECT_LT(RotationError(from_inverted.calibration.result->head_T_device, X), 0.002);
}

TEST(Streams, NonOverlappingStreamsAreAClearError) {
  std::mt19937_64 rng(13);
  const PoseStream hand = SyntheticHand(0.0, 10.0, 100.0, rng);
  const PoseStream eye = SyntheticHand(1000.0, 10.0, 30.0, rng);
  auto offset = EstimateTimeOffset(hand, eye);
  ASSERT_FALSE(offset.ok());
  EXPECT_NE(offset.error().find("do not overlap"), std::string::npos);
}

}  // namespace
}  // namespace holonav::calibration

namespace holonav::calibration {
namespace {

// Variance components of a linear model y = A theta + e whose rows carry sigma_a^2 I plus, in
// pairs, sigma_b^2 v v^T (a correlated source): iterated, the estimate finds both.
TEST(NoiseEstimate, RecoversTheVarianceComponentsOfALinearModel) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const double sigma_a = 0.5, sigma_b = 3.0;
  const int blocks = 400, unknowns = 4;
  Eigen::MatrixXd A(2 * blocks, unknowns);
  Eigen::VectorXd y(2 * blocks);
  std::vector<Eigen::Vector2d> v(blocks);
  for (int b = 0; b < blocks; ++b) {
    v[b] = Eigen::Vector2d(n(rng), n(rng)).normalized();
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < unknowns; ++c) A(2 * b + r, c) = n(rng);
    }
    const Eigen::Vector2d e = sigma_a * Eigen::Vector2d(n(rng), n(rng)) + sigma_b * n(rng) * v[b];
    y.segment<2>(2 * b) = A.middleRows<2>(2 * b) * Eigen::Vector4d(1, -2, 3, 0.5) + e;
  }
  double s_a = 1.0, s_b = 1.0;  // start far from the truth
  for (int round = 0; round < 50; ++round) {
    Eigen::MatrixXd Jw(2 * blocks, unknowns);
    Eigen::VectorXd yw(2 * blocks);
    std::vector<Eigen::Matrix2d> W(blocks);
    for (int b = 0; b < blocks; ++b) {
      const Eigen::Matrix2d sigma =
          s_a * s_a * Eigen::Matrix2d::Identity() + s_b * s_b * v[b] * v[b].transpose();
      W[b] = Eigen::Matrix2d(sigma.llt().matrixL()).inverse();
      Jw.middleRows<2>(2 * b) = W[b] * A.middleRows<2>(2 * b);
      yw.segment<2>(2 * b) = W[b] * y.segment<2>(2 * b);
    }
    const Eigen::VectorXd theta = Jw.colPivHouseholderQr().solve(yw);
    const Eigen::VectorXd residual = yw - Jw * theta;
    std::vector<NoiseBlock> noise;
    for (int b = 0; b < blocks; ++b) {
      const Eigen::Matrix2d M_a = s_a * s_a * W[b] * W[b].transpose();
      const Eigen::Matrix2d M_b = s_b * s_b * W[b] * v[b] * v[b].transpose() * W[b].transpose();
      noise.push_back({2 * b, 2, {{0, M_a}, {1, M_b}}});
    }
    const auto sums = ComponentSums(Jw, residual, noise, 2);
    EXPECT_NEAR(sums[0].redundancy + sums[1].redundancy, 2.0 * blocks - unknowns, 1e-6);
    s_a = UpdatedSigma(sums[0], s_a, 1.0, 0.0);
    s_b = UpdatedSigma(sums[1], s_b, 1.0, 0.0);
  }
  EXPECT_NEAR(s_a, sigma_a, 0.1 * sigma_a);
  EXPECT_NEAR(s_b, sigma_b, 0.1 * sigma_b);
}

// The prior counts as prior_dof residuals: with no redundancy the sigma stays at the prior.
TEST(NoiseEstimate, APriorHoldsAComponentWithoutRedundancy) {
  EXPECT_DOUBLE_EQ(UpdatedSigma({0.0, 0.0}, 0.7, 0.002, 2.0), 0.002);
  EXPECT_NEAR(UpdatedSigma({8.0, 8.0}, 1.0, 1.0, 2.0), 1.0, 1e-12);
  EXPECT_NEAR(UpdatedSigma({32.0, 8.0}, 1.0, 1.0, 0.0), 2.0, 1e-12);
}

// The bound on a sigma from the residuals alone: a component that owns its r residuals with p
// unknowns has 1/2 (r - p) of information on log sigma^2, so its sigma is known to
// 1/sqrt(2 (r - p)) (the textbook chi-square result); two components on disjoint rows each
// so; two that turn the same residuals alike are not told apart (not determined).
TEST(NoiseEstimate, TheCramerRaoBoundOfASigmaCountsItsRedundancy) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  const int rows = 30, unknowns = 3;
  Eigen::MatrixXd J(rows, unknowns);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < unknowns; ++c) J(r, c) = n(rng);
  const Eigen::MatrixXd I1 = Eigen::MatrixXd::Identity(1, 1);
  std::vector<NoiseBlock> one, two, confounded;
  for (int r = 0; r < rows; ++r) {
    one.push_back({r, 1, {{0, I1}}});
    two.push_back({r, 1, {{r < 20 ? 0 : 1, I1}}});
    confounded.push_back({r, 1, {{0, 0.5 * I1}, {1, 0.5 * I1}}});
  }
  const Eigen::MatrixXd info_one = ComponentInformation(J, one, 1);
  EXPECT_NEAR(info_one(0, 0), 0.5 * (rows - unknowns), 1e-9);
  const std::vector<double> bound_one = RelativeSigmaBounds(info_one, {true});
  EXPECT_NEAR(bound_one[0], 1.0 / std::sqrt(2.0 * (rows - unknowns)), 1e-9);
  // Disjoint rows: each near its own share (the unknowns' 3 spread over both), and jointly.
  const Eigen::MatrixXd info_two = ComponentInformation(J, two, 2);
  const auto sums = ComponentSums(J, Eigen::VectorXd::Zero(rows), two, 2);
  const std::vector<double> bound_two = RelativeSigmaBounds(info_two, {true, true});
  EXPECT_GT(bound_two[0], 1.0 / std::sqrt(2.0 * 20.0));
  EXPECT_LT(bound_two[0], 1.0 / std::sqrt(2.0 * (20.0 - unknowns)) * 1.1);
  EXPECT_NEAR(info_two(0, 0), 0.5 * sums[0].redundancy, 0.5);
  // Known (not estimated): left out, NaN.
  EXPECT_TRUE(std::isnan(RelativeSigmaBounds(info_two, {true, false})[1]));
  const std::vector<double> bound_confounded =
      RelativeSigmaBounds(ComponentInformation(J, confounded, 2), {true, true});
  EXPECT_TRUE(std::isinf(bound_confounded[0]) && std::isinf(bound_confounded[1]));
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Calibrations of independent-generator logs (tests/support/hand_eye_log): the estimated
/// sigmas of `component` and the rotation and translation errors.
struct GeneratedRuns {
  std::vector<double> sigma, rotation_error, translation_error, rotation_z;
};
GeneratedRuns CalibrateGenerated(testing::HandEyeLogOptions o, const std::string& component,
                                 const CalibrationOptions& options = {}, int seeds = 30) {
  GeneratedRuns runs;
  for (int seed = 1; seed <= seeds; ++seed) {
    o.seed = 700 + seed;
    const testing::HandEyeLog log = testing::MakeHandEyeLog(o);
    const CalibrationOutcome outcome = Calibrate(log.log, Method::kTwoRotation, options);
    EXPECT_TRUE(outcome.ok()) << outcome.message;
    if (!outcome.ok()) continue;
    const CalibrationResult& r = *outcome.result;
    if (!component.empty()) runs.sigma.push_back(r.noise_sigma.at(component));
    runs.rotation_error.push_back(RotationError(r.head_T_device, log.head_T_device));
    runs.translation_error.push_back(TranslationError(r.head_T_device, log.head_T_device));
    // The rotation error in units of its reported standard deviation (3 axes).
    const Eigen::Vector3d e = geometry::ToRotationVector(
        geometry::RotationOf(r.head_T_device).inverse() * geometry::RotationOf(log.head_T_device));
    runs.rotation_z.push_back((e.cwiseQuotient(r.stddev_rotation_rad)).norm());
  }
  return runs;
}

// The sigmas come from the log: five times the device noise gives a device sigma several times
// larger, and the floor plane's 3 mrad error, which a station does not average down, is seen.
TEST(NoiseFromTheData, TheStationSigmasFollowTheLog) {
  testing::HandEyeLogOptions quiet;
  quiet.device_noise_m = quiet.device_noise_rad = 0.3e-3;
  testing::HandEyeLogOptions loud = quiet;
  loud.device_noise_m = loud.device_noise_rad = 1.5e-3;
  const double quiet_sigma = Median(CalibrateGenerated(quiet, "device_translation_m").sigma);
  const double loud_sigma = Median(CalibrateGenerated(loud, "device_translation_m").sigma);
  EXPECT_GT(loud_sigma, 2.5 * quiet_sigma) << quiet_sigma << " " << loud_sigma;
  EXPECT_GT(loud_sigma, 0.8e-3);
  // The floor's estimate follows the log too when it may go below its documented accuracy.
  CalibrationOptions free_floor;
  free_floor.floor_sigmas_at_least_prior = false;
  const double floor_sigma =
      Median(CalibrateGenerated(quiet, "floor_normal_rad", free_floor).sigma);
  EXPECT_GT(floor_sigma, 1.5e-3);
  testing::HandEyeLogOptions flat = quiet;
  flat.floor_normal_noise_rad = 0.1e-3;
  EXPECT_LT(Median(CalibrateGenerated(flat, "floor_normal_rad", free_floor).sigma),
            0.6 * floor_sigma);
}

// A plane error that stations share (the app has not refitted the plane between them) reads low
// in the residuals: with every station's plane drawn anew the estimate is near the truth, with
// half of them keeping the last one's it is clearly below. So by default the floor sigmas do not
// go below the documented accuracy (the prior), and a worse plane still raises them.
TEST(NoiseFromTheData, ASharedFloorErrorReadsLowSoTheFloorSigmaKeepsItsDocumentedAccuracy) {
  CalibrationOptions free_floor;
  free_floor.floor_sigmas_at_least_prior = false;
  testing::HandEyeLogOptions fresh;
  fresh.device_noise_m = fresh.device_noise_rad = 0.8e-3;
  fresh.encoder_noise_rad = 0.5e-3;
  fresh.floor_keep_probability = 0.0;
  testing::HandEyeLogOptions shared = fresh;
  shared.floor_keep_probability = 0.5;
  const double fresh_sigma =
      Median(CalibrateGenerated(fresh, "floor_normal_rad", free_floor, 100).sigma);
  const double shared_sigma =
      Median(CalibrateGenerated(shared, "floor_normal_rad", free_floor, 100).sigma);
  EXPECT_GT(fresh_sigma, 0.85 * fresh.floor_normal_noise_rad) << fresh_sigma;
  EXPECT_LT(shared_sigma, 0.9 * fresh_sigma) << shared_sigma << " " << fresh_sigma;

  const GeneratedRuns kept = CalibrateGenerated(shared, "floor_normal_rad");
  const CalibrationOptions defaults;
  EXPECT_GE(*std::min_element(kept.sigma.begin(), kept.sigma.end()),
            defaults.sigma_floor_normal_rad);
  testing::HandEyeLogOptions worse = shared;
  worse.floor_normal_noise_rad = 10e-3;
  EXPECT_GT(Median(CalibrateGenerated(worse, "floor_normal_rad").sigma),
            2.0 * defaults.sigma_floor_normal_rad);
}

// Estimated noise beats the fixed priors where the log is unlike them (encoders 3 mrad), and
// the reported rotation uncertainty covers the error.
TEST(NoiseFromTheData, BeatsFixedWeightsAndReportsAnHonestUncertainty) {
  testing::HandEyeLogOptions o;
  o.encoder_noise_rad = 3e-3;
  o.device_noise_m = o.device_noise_rad = 0.3e-3;
  CalibrationOptions fixed;
  fixed.estimate_noise = false;
  const GeneratedRuns estimated = CalibrateGenerated(o, "");
  const GeneratedRuns constant = CalibrateGenerated(o, "", fixed);
  EXPECT_LT(Median(estimated.rotation_error), 0.8 * Median(constant.rotation_error));
  EXPECT_LT(Median(estimated.translation_error), 0.8 * Median(constant.translation_error));
  // |e / sigma| of a 3-D Gaussian has median ~1.54; allow for a model that is not the truth.
  EXPECT_LT(Median(estimated.rotation_z), 2.5);
  EXPECT_GT(Median(estimated.rotation_z), 0.6);
}

}  // namespace
}  // namespace holonav::calibration
