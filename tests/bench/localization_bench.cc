// holonav-bench-localization: the paper's Fig. 6 experiment on the simulated robot.
//   holonav-bench-localization [--seeds N] [--seconds S] [--plot docs/fig6-shake.png]
// The foot stands still while the head shakes (HeadYaw +-1.0 rad at 1.2 Hz, HeadPitch +-0.5 rad
// at 1.5 Hz) with the default encoder lag (60 ms) and torso sway. Each seed first calibrates
// the mount with the two-rotation motions (the whole pipeline), then localizes the foot with:
// no correction, floor correction (method.md §3), floor correction + lag compensation.
// Errors against the simulator's true foot at each device pose's instant: max and RMS of the
// position (cm) and heading (deg); the first 5 s are the lag estimator's warm-up and excluded
// for every mode alike.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "behavior/calibration_motions.h"
#include "calibration/calibrate.h"
#include "geometry/rigid_transform.h"
#include "localization/localizer.h"
#include "sdk/sim/sim_world.h"
#include "support/shake_stream.h"

namespace holonav {
namespace {

using Eigen::Isometry3d;

struct Mode {
  const char* name;
  bool floor;
  bool lag;
  bool hip_pivot;
};
const Mode kModes[] = {
    {"no correction", false, false, false},
    {"floor correction (paper, about the head)", true, false, false},
    {"floor + lag compensation (about the head)", true, true, false},
    {"floor + lag compensation, about Pepper's hip (HoloNav)", true, true, true}};

struct Trace {
  std::vector<double> t, position_cm, heading_deg;
  std::optional<double> lag_s;
};

/// The Fig. 6 shake on `world` for `seconds`: each device pose, and a robot sample every 10 ms,
/// go to every localizer; on_pose(k, pose, true map_T_foot at its instant, seconds since the
/// shake began) gets each pose localizer k emits.
template <class OnPose>
void Shake(sim::SimWorld& world, std::vector<localization::Localizer>& localizers, double seconds,
           OnPose on_pose) {
  std::map<double, Isometry3d> truth;  // device stamp -> true map_T_foot at that instant
  world.hololens.SetListener([&](const sim::DeviceMeasurement& m) {
    truth[m.sample.stamp] = m.true_map_T_foot;
    for (auto& l : localizers) l.AddDeviceSample(m.sample);
  });
  double next_robot = 0.0;
  world.pepper.AddStepListener([&](double now) {
    if (now + 1e-9 < next_robot) return;
    next_robot = now + 0.01;
    localization::RobotSample r{now, world.pepper.MeasuredHeadTFoot(), world.pepper.OdomTFoot()};
    for (auto& l : localizers) l.AddRobotSample(r);
  });
  const double t0 = world.pepper.Now();
  world.pepper.AddStepListener([&](double now) {
    const double t = now - t0;
    world.pepper.setAngles({"HeadYaw", "HeadPitch"},
                           {std::sin(2 * M_PI * 1.2 * t), 0.5 * std::sin(2 * M_PI * 1.5 * t)}, 1.0);
  });
  while (world.pepper.Now() - t0 < seconds) {
    world.pepper.Step();
    for (std::size_t k = 0; k < localizers.size(); ++k) {
      for (const auto& pose : localizers[k].TakeReady())
        on_pose(k, pose, truth.at(pose.device_stamp), pose.robot_time - t0);
    }
  }
}

/// One seed: calibrate, then shake and localize in the three modes at once (same data).
std::vector<Trace> RunShake(std::uint64_t seed, double seconds, double warmup) {
  sim::SimWorldOptions options;
  options.SetSeed(seed);
  sim::SimWorld world(options);
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
  auto log = motions.RunTwoRotation(nullptr, nullptr);
  const auto calibration = log ? calibration::Calibrate(*log, calibration::Method::kTwoRotation)
                               : calibration::CalibrationOutcome::Failure(
                                     calibration::FailureKind::kSolverFailed, log.error());
  if (!calibration.ok()) {
    std::fprintf(stderr, "calibration failed on seed %llu: %s\n",
                 static_cast<unsigned long long>(seed), calibration.message.c_str());
    std::exit(1);
  }
  std::vector<localization::Localizer> localizers;
  for (const Mode& m : kModes) {
    localization::LocalizerOptions o;
    o.floor_correction = m.floor;
    o.lag_compensation = m.lag;
    if (m.hip_pivot) o.tilt_pivot_in_foot = localization::kPepperHipPivotInFoot;
    localizers.emplace_back(calibration.result->head_T_device, o);
    localizers.back().SetMapTWorld(world.hololens.Options().MapTWorld());
  }
  std::vector<Trace> traces(std::size(kModes));
  Shake(world, localizers, seconds,
        [&](std::size_t k, const localization::FootPose& pose, const Isometry3d& true_map_T_foot,
            double t) {
          if (t < warmup) return;
          traces[k].t.push_back(t);
          traces[k].position_cm.push_back(
              (pose.map_T_foot.translation() - true_map_T_foot.translation()).head<2>().norm() *
              100.0);
          traces[k].heading_deg.push_back(
              std::abs(geometry::WrapAngle(pose.yaw - *geometry::YawOnFloor(true_map_T_foot))) *
              180.0 / M_PI);
        });
  for (std::size_t k = 0; k < localizers.size(); ++k) traces[k].lag_s = localizers[k].EncoderLag();

  return traces;
}

double Max(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}
double Rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? NAN : std::sqrt(s / v.size());
}

/// The Fig. 6 shake on the simulator with the given encoder lag, localized with the service's
/// defaults (prior 60 ± 40 ms, not told the lag) and the true mount, scored like LocalizeShake.
testing::ShakeScore SimulatorShake(int seed, double lag) {
  sim::SimWorldOptions options;
  options.SetSeed(static_cast<std::uint64_t>(seed));
  options.pepper.encoder_lag_s = lag;
  sim::SimWorld world(options);
  world.pepper.wakeUp();
  localization::LocalizerOptions o;
  o.tilt_pivot_in_foot = localization::kPepperHipPivotInFoot;
  std::vector<localization::Localizer> localizers{
      localization::Localizer(options.hololens.head_T_device, o)};
  localizers[0].SetMapTWorld(world.hololens.Options().MapTWorld());
  testing::ShakeScore score;
  Shake(world, localizers, 15.0,
        [&](std::size_t, const localization::FootPose& pose, const Isometry3d& true_map_T_foot,
            double t) {
          score.robot_time.push_back(t);
          score.position_m.push_back(
              (pose.map_T_foot.translation() - true_map_T_foot.translation()).head<2>().norm());
          score.heading_rad.push_back(
              std::abs(geometry::WrapAngle(pose.yaw - *geometry::YawOnFloor(true_map_T_foot))));
          score.state.push_back(pose.state);
        });
  score.lag_s = localizers[0].EncoderLag();
  return score;
}

/// Fig. 6 style: position error over time for each mode, one seed.
void Plot(const std::vector<Trace>& traces, const std::string& path, double seconds) {
  const int width = 1000, height = 520, left = 70, right = 20, top = 40, bottom = 60;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double y_max = 0.0;
  for (const Trace& t : traces) y_max = std::max(y_max, Max(t.position_cm));
  y_max = std::ceil(y_max / 10.0) * 10.0;
  const double x0 = traces[0].t.empty() ? 0.0 : traces[0].t.front();
  auto px = [&](double t) {
    return left + static_cast<int>((t - x0) / (seconds - x0) * (width - left - right));
  };
  auto py = [&](double v) {
    return height - bottom - static_cast<int>(v / y_max * (height - top - bottom));
  };
  for (double v = 0; v <= y_max + 1e-9; v += y_max / 5) {
    cv::line(image, {left, py(v)}, {width - right, py(v)}, cv::Scalar(220, 220, 220), 1);
    cv::putText(image, std::to_string(static_cast<int>(v)), {10, py(v) + 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  }
  for (double t = std::ceil(x0); t <= seconds; t += 2.0) {
    cv::putText(image, std::to_string(static_cast<int>(t)), {px(t) - 5, height - bottom + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  }
  cv::rectangle(image, {left, top}, {width - right, height - bottom}, cv::Scalar(0, 0, 0), 1);
  cv::putText(image, "foot position error (cm) while the head shakes; time (s)", {left, 25},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1);
  const cv::Scalar colours[] = {cv::Scalar(40, 40, 220), cv::Scalar(220, 120, 30),
                                cv::Scalar(160, 160, 40), cv::Scalar(40, 160, 40)};
  for (std::size_t k = 0; k < traces.size(); ++k) {
    for (std::size_t i = 1; i < traces[k].t.size(); ++i) {
      cv::line(image, {px(traces[k].t[i - 1]), py(traces[k].position_cm[i - 1])},
               {px(traces[k].t[i]), py(traces[k].position_cm[i])}, colours[k], 1, cv::LINE_AA);
    }
    cv::putText(image, kModes[k].name, {width - right - 520, top + 25 + 22 * static_cast<int>(k)},
                cv::FONT_HERSHEY_SIMPLEX, 0.55, colours[k], 2);
  }
  cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, 9});
}

/// Issue 16, start-up: lags the localizer is not told (its prior: 60 ± 40 ms), on shakes made
/// without the simulator (support/shake_stream.h) and on the simulator's Fig. 6 shake. Per lag,
/// over seeds: the worst ok pose, the share of poses ok after 5 s (median and lowest seed), when
/// the first ok pose came while the head shook, and what labelling every pose ok (before the
/// start-up criterion) let through in the first 5 s.
void StartUpTable(int seeds) {
  std::printf(
      "\n### Start-up with a lag the localizer is not told (prior 60 ± 40 ms), %d seeds per row\n\n"
      "| stream | lag (ms) | ok poses: max position (cm) | max heading (deg) | ok after 5 s: "
      "median | "
      "lowest | all poses in the first 5 s: max position (cm) / heading (deg) |\n"
      "|---|---|---|---|---|---|---|\n",
      seeds);
  // 0: shake_stream as issue 16 gives it; 1: shake_stream with another recorder's rates and
  // noise (device 30 Hz, 3 mrad, encoders 50 Hz, 3 mrad, transport 60 +- 20 ms, the shake 1.3x
  // as wide); 2: the simulator's Fig. 6 shake; 3: shake_stream over a slow Wi-Fi link
  // (transport 120 +- 30 ms against the clock mapping's nominal 30: the lag the localizer
  // measures is the encoders' minus 90 ms, negative for most rows).
  const char* const kStreams[] = {
      "shake_stream (not the simulator)", "shake_stream, noisier and sparser (not the simulator)",
      "simulator, Fig. 6 shake", "shake_stream, transport 120 ms (not the simulator)"};
  for (const int stream : {0, 1, 3, 2}) {
    const bool simulator = stream == 2;
    for (const double lag : {0.04, 0.06, 0.08, 0.10}) {
      double ok_position = 0, ok_heading = 0, early_position = 0, early_heading = 0;
      std::vector<double> shares;
      for (int seed = 1; seed <= seeds; ++seed) {
        testing::ShakeScore score;
        if (simulator) {
          score = SimulatorShake(seed, lag);
        } else {
          testing::ShakeStreamOptions o;
          o.encoder_lag_s = lag;
          o.seed = static_cast<std::uint64_t>(seed);
          o.seconds = 15.0;
          o.drive = seed % 2 == 0;
          if (stream == 1) {
            o.device_rate_hz = 30.0;
            o.device_rotation_noise_rad = 0.003;
            o.encoder_rate_hz = 50.0;
            o.encoder_noise_rad = 0.003;
            o.latency_s = 0.060;
            o.latency_jitter_s = 0.020;
            o.shake_scale = 1.3;
          }
          if (stream == 3) {
            o.latency_s = 0.120;
            o.latency_jitter_s = 0.030;
          }
          score = testing::LocalizeShake(testing::MakeShakeStream(o), {});
        }
        std::size_t late = 0, late_ok = 0;
        for (std::size_t i = 0; i < score.state.size(); ++i) {
          const bool ok = score.state[i] == localization::LocalizationState::kOk;
          if (ok) {
            ok_position = std::max(ok_position, score.position_m[i]);
            ok_heading = std::max(ok_heading, score.heading_rad[i]);
          }
          if (score.robot_time[i] <= 5.0) {
            early_position = std::max(early_position, score.position_m[i]);
            early_heading = std::max(early_heading, score.heading_rad[i]);
          } else {
            ++late;
            late_ok += ok ? 1 : 0;
          }
        }
        shares.push_back(late ? 100.0 * late_ok / late : 0.0);
      }
      std::sort(shares.begin(), shares.end());
      std::printf("| %s | %.0f | %.2f | %.2f | %.1f %% | %.1f %% | %.1f / %.1f |\n",
                  kStreams[stream], 1000 * lag, 100 * ok_position, ok_heading * 180 / M_PI,
                  shares[shares.size() / 2], shares.front(), 100 * early_position,
                  early_heading * 180 / M_PI);
    }
  }
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  int seeds = 10;
  double seconds = 25.0;  // 5 s warm-up + the paper's 20 s
  std::string plot;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0) seeds = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--seconds") == 0) seconds = std::max(6.0, std::atof(argv[i + 1]));
    if (std::strcmp(argv[i], "--plot") == 0) plot = argv[i + 1];
  }
  const double warmup = 5.0;
  std::printf(
      "## On-line localization: Fig. 6 (holonav-bench-localization --seeds %d --seconds %.0f)\n\n",
      seeds, seconds);
  std::printf("Foot still, head shaken %.0f s after a %.0f s warm-up; errors over all seeds.\n\n",
              seconds - warmup, warmup);
  std::printf(
      "| mode | position max (cm) | position RMS (cm) | heading max (deg) | heading RMS (deg) |\n");
  std::printf("|---|---|---|---|---|\n");
  std::vector<holonav::Trace> all(std::size(holonav::kModes));
  std::vector<double> lags;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto traces = holonav::RunShake(seed, seconds, warmup);
    if (seed == 1 && !plot.empty()) holonav::Plot(traces, plot, seconds);
    for (std::size_t k = 0; k < traces.size(); ++k) {
      all[k].position_cm.insert(all[k].position_cm.end(), traces[k].position_cm.begin(),
                                traces[k].position_cm.end());
      all[k].heading_deg.insert(all[k].heading_deg.end(), traces[k].heading_deg.begin(),
                                traces[k].heading_deg.end());
    }
    if (traces.back().lag_s) lags.push_back(*traces.back().lag_s);
  }
  for (std::size_t k = 0; k < all.size(); ++k) {
    std::printf("| %s | %.2f | %.2f | %.2f | %.2f |\n", holonav::kModes[k].name,
                holonav::Max(all[k].position_cm), holonav::Rms(all[k].position_cm),
                holonav::Max(all[k].heading_deg), holonav::Rms(all[k].heading_deg));
  }
  std::sort(lags.begin(), lags.end());
  if (!lags.empty()) {
    std::printf(
        "\nEncoder lag estimated (true 60 ms, against the clock mapping): median %.1f ms, range "
        "%.1f-%.1f ms\n",
        1000 * lags[lags.size() / 2], 1000 * lags.front(), 1000 * lags.back());
  }
  if (!plot.empty()) std::printf("\nPlot of seed 1: %s\n", plot.c_str());
  holonav::StartUpTable(seeds);
  return 0;
}
