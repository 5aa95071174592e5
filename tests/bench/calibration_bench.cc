// holonav-bench-calibration: the off-line calibration against the simulator's truth, side by
// side with OpenCV's calibrateHandEye on the same logs (issue: off-line calibration).
//   holonav-bench-calibration [--seeds N] [--markdown]
// 1. two-rotation logs (HeadYaw +-0.7, HeadPitch 0 / -0.35): error of HoloNav and of each
//    OpenCV method (TSAI, PARK, HORAUD, ANDREFF, DANIILIDIS) fed the same stations.
// 2. horizontal logs (2 spins, 2 drives, 5 floor samples): HoloNav and OpenCV.
// 3. the paper's Table 1 protocol: 5 repetitions per method, mean and std.
// Errors: translation |t - t_true| in mm, rotation angle of R^-1 R_true in mrad; median and
// 95th percentile over the seeds.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/calib3d.hpp>
#include <random>
#include <string>
#include <vector>

#include "behavior/calibration_motions.h"
#include "calibration/calibrate.h"
#include "calibration/hand_eye_streams.h"
#include "geometry/rigid_transform.h"
#include "sdk/sim/sim_world.h"
#include "stats.h"
#include "support/hand_eye_log.h"

namespace holonav {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

struct Error2 {
  double translation_mm = NAN;
  double rotation_mrad = NAN;
};

Error2 MountError(const Isometry3d& estimate, const Isometry3d& truth) {
  return {
      (estimate.translation() - truth.translation()).norm() * 1000.0,
      geometry::AngleBetween(geometry::RotationOf(estimate), geometry::RotationOf(truth)) * 1000.0};
}

using bench::Percentile;

struct Log {
  calibration::CalibrationLog log;
  Isometry3d truth;
};

/// A what-if change to the standard motions or noise, to show what limits a figure.
struct Variant {
  double nod_rad = -0.35;         ///< two-rotation: HeadPitch of the nod
  double drift_fraction = 0.01;   ///< HoloLens drift per metre
  bool floor_plane_noise = true;  ///< the app's plane with its documented 3 mm / 3 mrad error
};

Log Simulate(const std::string& method, std::uint64_t seed, const Variant& variant = {}) {
  sim::SimWorldOptions options;
  options.SetSeed(seed);
  options.hololens.drift_fraction = variant.drift_fraction;
  if (!variant.floor_plane_noise) {
    options.hololens.floor_plane_normal_noise_rad = options.hololens.floor_plane_height_noise_m = 0;
  }
  sim::SimWorld world(options);
  behavior::CalibrationMotionOptions motion_options;
  motion_options.head_pitch_rad = variant.nod_rad;
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, motion_options);
  auto log = method == "two-rotation" ? motions.RunTwoRotation(nullptr, nullptr)
                                      : motions.RunHorizontal(nullptr, nullptr);
  if (!log) {
    std::fprintf(stderr, "simulation failed (seed %llu): %s\n",
                 static_cast<unsigned long long>(seed), log.error().c_str());
    std::exit(1);
  }
  return {*log, world.hololens.Options().head_T_device};
}

cv::Mat ToCv(const Eigen::Matrix3d& R) {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.at<double>(r, c) = R(r, c);
  return m;
}
cv::Mat ToCv(const Vector3d& t) { return (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z()); }

/// OpenCV's calibrateHandEye on the log's stations: gripper = head in odom, target = the
/// HoloLens world seen from the device (target2cam = device_T_world); cam2gripper = head_T_device.
/// OpenCV forms its motions from the station poses itself (all pairs), so it is given the
/// distinct stations (a station whose head pose repeats an earlier one within 0.05 rad and
/// 5 mm is left out: OpenCV fails on zero motions); every transition of the log is still one
/// of its motions. Returns a NaN transform when OpenCV throws.
Isometry3d OpenCvHandEye(const calibration::CalibrationLog& log,
                         cv::HandEyeCalibrationMethod method) {
  std::vector<cv::Mat> R_gripper2base, t_gripper2base, R_target2cam, t_target2cam;
  std::vector<Isometry3d> used;
  for (const auto& s : log.stations) {
    bool repeated = false;
    for (const Isometry3d& u : used) {
      repeated |= geometry::AngleBetween(geometry::RotationOf(u),
                                         geometry::RotationOf(s.odom_T_head)) < 0.05 &&
                  (u.translation() - s.odom_T_head.translation()).norm() < 0.005;
    }
    if (repeated) continue;
    used.push_back(s.odom_T_head);
    R_gripper2base.push_back(ToCv(Eigen::Matrix3d(s.odom_T_head.rotation())));
    t_gripper2base.push_back(ToCv(Vector3d(s.odom_T_head.translation())));
    const Isometry3d device_T_world = s.world_T_device.inverse(Eigen::Isometry);
    R_target2cam.push_back(ToCv(Eigen::Matrix3d(device_T_world.rotation())));
    t_target2cam.push_back(ToCv(Vector3d(device_T_world.translation())));
  }
  cv::Mat R, t;
  try {
    cv::calibrateHandEye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, R, t, method);
  } catch (const cv::Exception&) {
    Isometry3d failed;
    failed.matrix().setConstant(NAN);
    return failed;
  }
  Isometry3d X = Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = R.at<double>(r, c);
    X.translation()[r] = t.at<double>(r);
  }
  // Re-orthonormalise (OpenCV's output is orthonormal to ~1e-12 already).
  X.linear() = Eigen::Quaterniond(X.rotation()).normalized().toRotationMatrix();
  return X;
}

const std::vector<std::pair<std::string, cv::HandEyeCalibrationMethod>> kOpenCvMethods = {
    {"OpenCV TSAI", cv::CALIB_HAND_EYE_TSAI},
    {"OpenCV PARK", cv::CALIB_HAND_EYE_PARK},
    {"OpenCV HORAUD", cv::CALIB_HAND_EYE_HORAUD},
    {"OpenCV ANDREFF", cv::CALIB_HAND_EYE_ANDREFF},
    {"OpenCV DANIILIDIS", cv::CALIB_HAND_EYE_DANIILIDIS}};

struct Row {
  std::vector<double> translation_mm, rotation_mrad, micros;
  int failures = 0;
};

void PrintTable(const char* title, const std::vector<std::string>& order,
                std::map<std::string, Row>& rows, int seeds) {
  std::printf("\n%s (%d seeds)\n\n", title, seeds);
  std::printf(
      "| solver | translation median (mm) | translation p95 (mm) | rotation median (mrad) | "
      "rotation p95 (mrad) | time median (us) | failed |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const std::string& name : order) {
    Row& r = rows[name];
    std::printf("| %s | %.3f | %.3f | %.3f | %.3f | %.0f | %d |\n", name.c_str(),
                Percentile(r.translation_mm, 0.5), Percentile(r.translation_mm, 0.95),
                Percentile(r.rotation_mrad, 0.5), Percentile(r.rotation_mrad, 0.95),
                Percentile(r.micros, 0.5), r.failures);
  }
}

double Micros(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
      .count();
}

void RunAccuracy(const std::string& method, int seeds, const Variant& variant = {},
                 const std::string& what_if = "") {
  std::map<std::string, Row> rows;
  std::vector<std::string> order = {"HoloNav (linear only)", "HoloNav"};
  for (const auto& [name, unused] : kOpenCvMethods) order.push_back(name);
  for (int seed = 1; seed <= seeds; ++seed) {
    const Log log = Simulate(method, 1000 + seed, variant);
    auto start = std::chrono::steady_clock::now();
    const calibration::CalibrationOutcome outcome = calibration::Calibrate(
        log.log, method == "two-rotation" ? calibration::Method::kTwoRotation
                                          : calibration::Method::kHorizontal);
    const double micros = Micros(start);
    if (!outcome.ok()) {
      rows["HoloNav"].failures++;
      rows["HoloNav (linear only)"].failures++;
      std::fprintf(stderr, "HoloNav failed on seed %d: %s\n", seed, outcome.message.c_str());
    } else {
      const Error2 e = MountError(outcome.result->head_T_device, log.truth);
      rows["HoloNav"].translation_mm.push_back(e.translation_mm);
      rows["HoloNav"].rotation_mrad.push_back(e.rotation_mrad);
      rows["HoloNav"].micros.push_back(micros);
      const Error2 l = MountError(outcome.result->linear_head_T_device, log.truth);
      rows["HoloNav (linear only)"].translation_mm.push_back(l.translation_mm);
      rows["HoloNav (linear only)"].rotation_mrad.push_back(l.rotation_mrad);
    }
    for (const auto& [name, cv_method] : kOpenCvMethods) {
      start = std::chrono::steady_clock::now();
      const Isometry3d X = OpenCvHandEye(log.log, cv_method);
      const double us = Micros(start);
      const Error2 e = MountError(X, log.truth);
      if (!X.matrix().allFinite()) {
        rows[name].failures++;
        continue;
      }
      rows[name].translation_mm.push_back(e.translation_mm);
      rows[name].rotation_mrad.push_back(e.rotation_mrad);
      rows[name].micros.push_back(us);
    }
  }
  PrintTable((method + " calibration logs, error against the true mount" + what_if).c_str(), order,
             rows, seeds);
}

/// The median of per-log Cramér-Rao bounds on a sigma (fractions of it), as a percentage;
/// "not determined" when more than half the logs do not determine it.
std::string BoundText(std::vector<double> bounds) {
  if (bounds.empty()) return "-";
  const double median = Percentile(bounds, 0.5);
  if (!std::isfinite(median)) return "not determined";
  char text[32];
  std::snprintf(text, sizeof text, "+-%.0f %%", 100.0 * median);
  return text;
}

/// Issue 16: two-rotation logs from an independent generator (tests/support/hand_eye_log.h:
/// its own kinematic chain, noise levels unlike the simulator's, a floor plane error that a
/// station does not average down), over station layouts x device noise x encoder noise x floor
/// samples. Per cell, median errors of: HoloNav (noise estimated from each log); HoloNav told the
/// generator's sigmas (fixed weights: what the estimate could reach); the bound, the median of
/// |N(0, C)| with C the solver's covariance at the generator's sigmas (the Cramér-Rao bound of
/// the solver's noise model, which is close to but not the generator's); the best OpenCV method
/// (translation and rotation separately); and HoloNav / best OpenCV.
void RunIndependentTable(int seeds) {
  std::printf(
      "\nTwo-rotation logs from an independent generator (tests/support/hand_eye_log), %d seeds "
      "per cell: median errors, t in mm, R in mrad\n\n",
      seeds);
  std::printf(
      "| layout | device (mm, mrad) | encoders (mrad) | floor | HoloNav t / R | told the noise "
      "t / R | bound t / R | best OpenCV t | best OpenCV R | HoloNav / OpenCV t | R | the log's "
      "own bound on its device R / encoder sigma |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int cells = 0, ahead_t = 0, ahead_r = 0;
  std::vector<double> ratios_t, ratios_r;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (testing::StationLayout layout :
       {testing::StationLayout::kMinimal, testing::StationLayout::kBehavior}) {
    for (double device : {0.3e-3, 0.8e-3, 1.5e-3}) {
      for (double encoder : {0.5e-3, 1.5e-3, 3e-3}) {
        for (bool floor : {false, true}) {
          std::map<std::string, Row> rows;
          std::vector<double> device_bound, encoder_bound;  // NoiseSigmaBound, fractions
          calibration::CalibrationOptions told;
          told.estimate_noise = false;
          told.sigma_device_rotation_rad = told.sigma_device_translation_m = device;
          told.sigma_encoder_rad = encoder;
          for (int seed = 1; seed <= seeds; ++seed) {
            testing::HandEyeLogOptions o;
            o.layout = layout;
            o.device_noise_m = o.device_noise_rad = device;
            o.encoder_noise_rad = encoder;
            o.floor = floor;
            o.seed = 5000 + seed;
            told.sigma_floor_normal_rad = o.floor_normal_noise_rad;
            told.sigma_floor_height_m = o.floor_height_noise_m;
            const testing::HandEyeLog log = testing::MakeHandEyeLog(o);
            const auto outcome = calibration::Calibrate(log.log, calibration::Method::kTwoRotation);
            const auto oracle =
                calibration::Calibrate(log.log, calibration::Method::kTwoRotation, told);
            if (!outcome.ok() || !oracle.ok()) {
              rows["HoloNav"].failures++;
              continue;
            }
            const auto& bounds = outcome.result->noise_sigma_bound;
            if (bounds.count("device_rotation_rad") && bounds.count("encoders_rad")) {
              device_bound.push_back(bounds.at("device_rotation_rad"));
              encoder_bound.push_back(bounds.at("encoders_rad"));
            }
            for (const auto& [name, result] :
                 {std::pair{"HoloNav", &*outcome.result}, std::pair{"told", &*oracle.result}}) {
              const Error2 e = MountError(result->head_T_device, log.head_T_device);
              rows[name].translation_mm.push_back(e.translation_mm);
              rows[name].rotation_mrad.push_back(e.rotation_mrad);
            }
            // One draw of the bound's error per seed: the median over seeds is its median.
            const calibration::CalibrationResult& r = *oracle.result;
            Vector3d dt, dr;
            for (int i = 0; i < 3; ++i) {
              dt[i] = r.stddev_translation_m[i] * gauss(rng);
              dr[i] = r.stddev_rotation_rad[i] * gauss(rng);
            }
            rows["bound"].translation_mm.push_back(1000.0 * dt.norm());
            rows["bound"].rotation_mrad.push_back(1000.0 * dr.norm());
            for (const auto& [name, cv_method] : kOpenCvMethods) {
              const Isometry3d X = OpenCvHandEye(log.log, cv_method);
              if (!X.matrix().allFinite()) continue;
              const Error2 e = MountError(X, log.head_T_device);
              rows[name].translation_mm.push_back(e.translation_mm);
              rows[name].rotation_mrad.push_back(e.rotation_mrad);
            }
          }
          double best_t = INFINITY, best_r = INFINITY;
          std::string best_t_name, best_r_name;
          for (const auto& [name, unused] : kOpenCvMethods) {
            const double t = Percentile(rows[name].translation_mm, 0.5);
            const double r = Percentile(rows[name].rotation_mrad, 0.5);
            if (t < best_t) best_t = t, best_t_name = name.substr(7);
            if (r < best_r) best_r = r, best_r_name = name.substr(7);
          }
          auto median = [&](const char* name, bool rotation) {
            return Percentile(rotation ? rows[name].rotation_mrad : rows[name].translation_mm, 0.5);
          };
          const double t = median("HoloNav", false), r = median("HoloNav", true);
          ++cells;
          ahead_t += t < best_t;
          ahead_r += r < best_r;
          ratios_t.push_back(t / best_t);
          ratios_r.push_back(r / best_r);
          std::printf(
              "| %s | %.1f | %.1f | %s | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.2f (%s) | "
              "%.2f (%s) | %s%.2fx%s | %s%.2fx%s | %s / %s |%s\n",
              testing::StationLayoutName(layout), device * 1e3, encoder * 1e3,
              floor ? "with" : "without", t, r, median("told", false), median("told", true),
              median("bound", false), median("bound", true), best_t, best_t_name.c_str(), best_r,
              best_r_name.c_str(), t < best_t ? "" : "**", t / best_t, t < best_t ? "" : "**",
              r < best_r ? "" : "**", r / best_r, r < best_r ? "" : "**",
              BoundText(device_bound).c_str(), BoundText(encoder_bound).c_str(),
              rows["HoloNav"].failures
                  ? (" " + std::to_string(rows["HoloNav"].failures) + " failed").c_str()
                  : "");
        }
      }
    }
  }
  std::printf(
      "\nAhead of the best OpenCV median: translation in %d of %d cells, rotation in %d of %d; "
      "ratio median %.2fx / %.2fx, worst %.2fx / %.2fx\n",
      ahead_t, cells, ahead_r, cells, Percentile(ratios_t, 0.5), Percentile(ratios_r, 0.5),
      *std::max_element(ratios_t.begin(), ratios_t.end()),
      *std::max_element(ratios_r.begin(), ratios_r.end()));
}

/// The paper's Table 1: 5 repetitions, mean and std of x, y, z, angle and axis.
void RunTableOne() {
  struct PaperRow {
    const char* name;
    double x, y, z, angle, ax, ay, az;
  };
  const PaperRow paper[] = {
      {"paper two-rotation mean", 0.083285, 0.031271, 0.129084, 1.66594, 0.511814, -0.49433,
       -0.70262},
      {"paper two-rotation std", 0.000531, 0.000906, 0.00169, 0.000391, 0.000877, 0.000786,
       0.000232},
      {"paper horizontal mean", 0.101651, 0.031098, 0.11713, 1.642449, 0.52515, -0.47133, -0.70838},
      {"paper horizontal std", 0.004845, 0.002489, 0.002671, 0.010782, 0.015054, 0.00668,
       0.007034}};
  std::printf(
      "\nThe paper's Table 1 protocol: 5 repetitions per method (seeds 1-5), same layout\n");
  std::printf("(simulated truth: the paper's two-rotation mean)\n\n");
  std::printf(
      "| method | x (m) | y (m) | z (m) | angle (rad) | axis |\n|---|---|---|---|---|---|\n");
  for (const std::string method : {"two-rotation", "horizontal"}) {
    std::vector<Eigen::Matrix<double, 7, 1>> values;
    for (int seed = 1; seed <= 5; ++seed) {
      const Log log = Simulate(method, seed);
      const auto outcome = calibration::Calibrate(log.log, method == "two-rotation"
                                                               ? calibration::Method::kTwoRotation
                                                               : calibration::Method::kHorizontal);
      if (!outcome.ok()) continue;
      const Isometry3d& X = outcome.result->head_T_device;
      const Vector3d rv = geometry::ToRotationVector(geometry::RotationOf(X));
      Eigen::Matrix<double, 7, 1> v;
      v << X.translation(), rv.norm(), rv.normalized();
      values.push_back(v);
    }
    Eigen::Matrix<double, 7, 1> mean = Eigen::Matrix<double, 7, 1>::Zero(), var = mean;
    for (const auto& v : values) mean += v / values.size();
    for (const auto& v : values) var += (v - mean).cwiseAbs2() / (values.size() - 1);
    const Eigen::Matrix<double, 7, 1> sd = var.cwiseSqrt();
    std::printf("| HoloNav %s, mean | %.6f | %.6f | %.6f | %.6f | (%.6f, %.6f, %.6f) |\n",
                method.c_str(), mean[0], mean[1], mean[2], mean[3], mean[4], mean[5], mean[6]);
    std::printf("| HoloNav %s, std | %.6f | %.6f | %.6f | %.6f | (%.6f, %.6f, %.6f) |\n",
                method.c_str(), sd[0], sd[1], sd[2], sd[3], sd[4], sd[5], sd[6]);
    for (const PaperRow& p : paper) {
      if (std::string(p.name).find(method) == std::string::npos) continue;
      std::printf("| %s | %.6f | %.6f | %.6f | %.6f | (%.6f, %.6f, %.6f) |\n", p.name, p.x, p.y,
                  p.z, p.angle, p.ax, p.ay, p.az);
    }
  }
}

/// The continuous-stream path on the real hand-eye datasets (shared/data/handeye).
void RunHandEyeDatasets() {
  struct Dataset {
    const char* name;
    const char* hand;
    const char* eye;
  };
  const std::string root = std::string(HOLONAV_BINARY_DIR) + "/data/handeye/";
  const Dataset datasets[] = {
      {"robot_arm_w_color_camera_real",
       "robot_arm_w_color_camera_real/robot_arm/"
       "robot_arm_complete_bag_color_and_ir_base_link_sr300_hinge.csv",
       "robot_arm_w_color_camera_real/robot_arm/robot_arm_complete_bag_color_and_ir_target_ir.csv"},
      {"robot_arm_w_color_camera_sim",
       "robot_arm_w_color_camera_sim/robot_arm_w_color_camera_sim/robot_arm_sim_hand.csv",
       "robot_arm_w_color_camera_sim/robot_arm_w_color_camera_sim/robot_arm_sim_camera.csv"},
      {"prime_sense_color_w_vicon_1",
       "prime_sense_color_w_vicon_1/prime_sense_1/2017-04-09-18-13-10_vicon_prime_sense.csv",
       "prime_sense_color_w_vicon_1/prime_sense_1/2017-04-09-18-13-10_W_camera_rgb_image_raw.csv"}};
  std::printf("\nContinuous streams: the real hand-eye datasets (holonav-calib --hand --eye)\n\n");
  std::printf(
      "| dataset | time offset (s) | pairs used / rejected | eye read as | t (mm) | rotation | "
      "residual RMS | time (ms) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Dataset& d : datasets) {
    auto hand = calibration::ReadPoseStreamCsv(root + d.hand);
    auto eye = calibration::ReadPoseStreamCsv(root + d.eye);
    if (!hand || !eye) {
      std::printf("| %s | cannot read: %s |\n", d.name,
                  (hand ? eye.error() : hand.error()).c_str());
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    const calibration::StreamCalibration r =
        calibration::CalibrateFromStreams(hand->poses, eye->poses);
    const double ms = Micros(start) / 1000.0;
    if (!r.calibration.ok()) {
      std::printf("| %s | %.4f | - | - | refused: %s | | | %.0f |\n", d.name, r.time_offset_s,
                  r.calibration.message.c_str(), ms);
      continue;
    }
    const calibration::CalibrationResult& c = *r.calibration.result;
    const Vector3d t = c.head_T_device.translation() * 1000.0;
    const Vector3d rv = geometry::ToRotationVector(geometry::RotationOf(c.head_T_device));
    std::printf(
        "| %s | %.4f | %zu / %zu | %s | (%.1f, %.1f, %.1f) +- (%.1f, %.1f, %.1f) | %.2f deg about "
        "(%.3f, %.3f, %.3f) | %.1f mrad, %.1f mm | %.0f |\n",
        d.name, r.time_offset_s, r.pairs_used, r.pairs_rejected,
        r.eye_convention == calibration::EyeConvention::kTargetInEye ? "target in eye"
                                                                     : "eye in world",
        t.x(), t.y(), t.z(), 1000 * c.stddev_translation_m.x(), 1000 * c.stddev_translation_m.y(),
        1000 * c.stddev_translation_m.z(), rv.norm() * 180 / M_PI, rv.normalized().x(),
        rv.normalized().y(), rv.normalized().z(), 1000 * c.residual_rms.at("rotation_rad"),
        1000 * c.residual_rms.at("translation_m"), ms);
  }
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  int seeds = 50;
  bool independent_only = false;
  for (int i = 1; i < argc; ++i) {
    if (i + 1 < argc && std::strcmp(argv[i], "--seeds") == 0)
      seeds = std::max(5, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--independent") == 0) independent_only = true;
  }
  if (independent_only) {
    holonav::RunIndependentTable(seeds);
    return 0;
  }
  std::printf("## Off-line calibration (holonav-bench-calibration --seeds %d)\n", seeds);
  holonav::RunAccuracy("two-rotation", seeds);
  holonav::RunAccuracy("horizontal", seeds);
  holonav::RunIndependentTable(seeds);
  holonav::RunTableOne();
  holonav::RunHandEyeDatasets();
  std::printf("\n### What limits the figures (diagnostics, not the standard motions)\n");
  holonav::Variant deeper_nod;
  deeper_nod.nod_rad = -0.6;
  holonav::RunAccuracy("two-rotation", seeds, deeper_nod, ", what if: nod to HeadPitch -0.6 rad");
  holonav::Variant exact_floor;
  exact_floor.floor_plane_noise = false;
  holonav::RunAccuracy("two-rotation", seeds, exact_floor, ", what if: an exact floor plane");
  holonav::Variant no_drift;
  no_drift.drift_fraction = 0.0;
  holonav::RunAccuracy("horizontal", seeds, no_drift, ", what if: no HoloLens drift");
  return 0;
}
