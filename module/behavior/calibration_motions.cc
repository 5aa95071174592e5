#include "behavior/calibration_motions.h"

#include <cmath>

#include "geometry/rigid_transform.h"
#include "localization/time_alignment.h"

namespace holonav::behavior {

using calibration::CalibrationLog;
using calibration::Station;
using calibration::Transition;
using calibration::TransitionKind;
using Eigen::Isometry3d;

namespace {

const Error kCancelled{"cancelled"};

}  // namespace

Status CalibrationMotionOptions::Validate() const {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(head_speed_fraction, 0.01, 1.0))
    return Status::Failure("head_speed_fraction must be in [0.01, 1]");
  if (!in(std::abs(head_yaw_rad), 0.1, 2.0))
    return Status::Failure("head_yaw_rad must be in [0.1, 2] rad");
  if (!in(head_pitch_rad, -0.7, 0.6) || std::abs(head_pitch_rad) < 0.1) {
    return Status::Failure("head_pitch_rad must be in [-0.7, 0.6] rad and at least 0.1 rad from 0");
  }
  if (!in(std::abs(spin_angle_rad), 0.2, 3.0))
    return Status::Failure("spin_angle_rad must be in [0.2, 3] rad");
  if (!in(drive_distance_m, 0.1, 3.0))
    return Status::Failure("drive_distance_m must be in [0.1, 3] m");
  if (!in(still_window_s, 0.05, 5.0))
    return Status::Failure("still_window_s must be in [0.05, 5] s");
  if (!in(record_s, 0.1, 10.0)) return Status::Failure("record_s must be in [0.1, 10] s");
  if (!in(robot_rate_hz, 1.0, 1000.0)) return Status::Failure("robot_rate_hz must be in [1, 1000]");
  if (!in(settle_timeout_s, 0.5, 120.0))
    return Status::Failure("settle_timeout_s must be in [0.5, 120] s");
  return Status::Ok();
}

CalibrationMotions::CalibrationMotions(sdk::Motion& motion, RobotClock& clock,
                                       const DeviceFeed& feed,
                                       const CalibrationMotionOptions& options)
    : motion_(motion), clock_(clock), feed_(feed), options_(options) {}

Status CalibrationMotions::WaitUntilStill(const CancelCheck& cancelled) {
  const double start = clock_.Now();
  std::vector<double> previous_head = motion_.getAngles({"HeadYaw", "HeadPitch"}, false);
  double spread_m = 0.0, spread_rad = 0.0;
  std::size_t count = 0;
  while (clock_.Now() - start < options_.settle_timeout_s) {
    if (cancelled && cancelled()) return Status::Failure(kCancelled.message);
    clock_.Sleep(0.05);
    const std::vector<double> head = motion_.getAngles({"HeadYaw", "HeadPitch"}, false);
    const bool head_still =
        std::abs(head[0] - previous_head[0]) < 1e-4 && std::abs(head[1] - previous_head[1]) < 1e-4;
    previous_head = head;
    const double now = clock_.Now();
    std::vector<Isometry3d> poses;
    for (const DeviceReading& r : feed_.Between(now - options_.still_window_s, now)) {
      if (r.tracking_ok) poses.push_back(r.world_T_device);
    }
    count = poses.size();
    if (count < 5 || !head_still || motion_.moveIsActive()) continue;
    const Isometry3d mean = *geometry::AveragePoses(poses);
    spread_m = spread_rad = 0.0;
    for (const Isometry3d& p : poses) {
      spread_m = std::max(spread_m, (p.translation() - mean.translation()).norm());
      spread_rad = std::max(
          spread_rad, geometry::AngleBetween(geometry::RotationOf(p), geometry::RotationOf(mean)));
    }
    if (spread_m <= options_.still_position_m && spread_rad <= options_.still_rotation_rad) {
      return Status::Ok();
    }
  }
  if (count < 5) {
    return Status::Failure("no tracked HoloLens poses arrived (" + std::to_string(count) +
                           " in the last " + std::to_string(options_.still_window_s) +
                           " s): is the companion app connected and tracking?");
  }
  return Status::Failure("the HoloLens never became still (spread " +
                         std::to_string(spread_m * 1000.0) + " mm, " +
                         std::to_string(spread_rad * 1000.0) + " mrad)");
}

Result<Station> CalibrationMotions::RecordStation(bool with_floor, const CancelCheck& cancelled) {
  if (Status s = WaitUntilStill(cancelled); !s.ok) return Error{s.message};
  const double t0 = clock_.Now();
  std::vector<Isometry3d> odom_T_head, head_T_foot;
  const double period = 1.0 / options_.robot_rate_hz;
  while (clock_.Now() - t0 < options_.record_s) {
    if (cancelled && cancelled()) return kCancelled;
    odom_T_head.push_back(
        geometry::FromRowMajor(motion_.getTransform("Head", sdk::Space::kWorld, true)));
    head_T_foot.push_back(
        geometry::FromRowMajor(motion_.getTransform("Head", sdk::Space::kRobot, true))
            .inverse(Eigen::Isometry));
    foot_q_head_.push_back({clock_.Now(), geometry::RotationOf(head_T_foot.back()).inverse()});
    clock_.Sleep(period);
  }
  const double t1 = clock_.Now();
  std::vector<Isometry3d> world_T_device;
  double height_sum = 0.0;
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  int floor_count = 0;
  for (const DeviceReading& r : feed_.Between(t0, t1)) {
    if (!r.tracking_ok) continue;
    world_T_device.push_back(r.world_T_device);
    if (r.floor) {
      height_sum += r.floor->height_m;
      normal_sum += r.floor->normal_in_device;
      ++floor_count;
    }
  }
  if (world_T_device.size() < 5) {
    return Error{"too few HoloLens poses while recording a station (" +
                 std::to_string(world_T_device.size()) + ")"};
  }
  Station station;
  station.stamp = 0.5 * (t0 + t1);
  station.odom_T_head = *geometry::AveragePoses(odom_T_head);
  station.head_T_foot = *geometry::AveragePoses(head_T_foot);
  station.world_T_device = *geometry::AveragePoses(world_T_device);
  if (with_floor) {
    if (floor_count == 0) return Error{"no floor samples from the HoloLens at this station"};
    station.floor = calibration::FloorSample{height_sum / floor_count, normal_sum.normalized()};
  }
  return station;
}

void CalibrationMotions::SampleEncoders() {
  const Isometry3d foot_T_head =
      geometry::FromRowMajor(motion_.getTransform("Head", sdk::Space::kRobot, true));
  foot_q_head_.push_back({clock_.Now(), geometry::RotationOf(foot_T_head)});
}

Status CalibrationMotions::MoveHead(double yaw, double pitch, const CancelCheck& cancelled) {
  const std::vector<std::string> names = {"HeadYaw", "HeadPitch"};
  motion_.setAngles(names, {yaw, pitch}, options_.head_speed_fraction);
  const double period = 1.0 / options_.robot_rate_hz;
  const double t0 = clock_.Now();
  std::vector<double> previous = motion_.getAngles(names, true);
  while (clock_.Now() - t0 < options_.settle_timeout_s) {
    if (cancelled && cancelled()) return Status::Failure(kCancelled.message);
    clock_.Sleep(period);
    SampleEncoders();
    const std::vector<double> q = motion_.getAngles(names, true);
    const bool there =
        q.size() == 2 && std::abs(q[0] - yaw) < 0.01 && std::abs(q[1] - pitch) < 0.01;
    const bool stopped = q.size() == 2 && previous.size() == 2 &&
                         std::abs(q[0] - previous[0]) + std::abs(q[1] - previous[1]) < 1e-4;
    previous = q;
    if (there && stopped) return Status::Ok();
  }
  return Status::Failure("the head did not reach (" + std::to_string(yaw) + ", " +
                         std::to_string(pitch) + ") rad within " +
                         std::to_string(options_.settle_timeout_s) + " s");
}

std::optional<calibration::EncoderLagMeasurement> CalibrationMotions::MeasureEncoderLag(
    double t0, double t1) const {
  // The clock mapping from every pose of the run, then both kinds of sample in time order.
  const std::vector<DeviceReading> device = feed_.Between(t0, t1);
  localization::ClockOffsetEstimator clock;
  for (const DeviceReading& r : device) {
    if (std::isfinite(r.device_stamp)) clock.Add(r.device_stamp, r.received_s);
  }
  if (!clock.Backed()) return std::nullopt;
  const double offset = *clock.Offset();
  localization::LagOptions lag_options;
  lag_options.prior_s.reset();  // measured, not assumed
  localization::EncoderLagEstimator lag(lag_options);
  std::size_t e = 0;
  for (const DeviceReading& r : device) {
    if (!std::isfinite(r.device_stamp) || !r.tracking_ok) continue;
    const double t = r.device_stamp - offset;  // robot clock
    while (e < foot_q_head_.size() && foot_q_head_[e].first <= t) {
      if (foot_q_head_[e].first >= t0)
        lag.AddEncoders(foot_q_head_[e].first, foot_q_head_[e].second);
      ++e;
    }
    lag.AddDevice(r.device_stamp, offset, geometry::RotationOf(r.world_T_device), 0.0);
  }
  if (lag.Measurements() == 0 || !lag.Lag()) return std::nullopt;
  return calibration::EncoderLagMeasurement{*lag.Lag(), lag.LagSigma(t1), lag.Measurements()};
}

Result<CalibrationLog> CalibrationMotions::RunTwoRotation(const ProgressCallback& progress,
                                                          const CancelCheck& cancelled) {
  struct HeadPose {
    double yaw, pitch;
    const char* step;
  };
  const double yaw = options_.head_yaw_rad;
  const double pitch = options_.head_pitch_rad;
  const HeadPose poses[] = {{0.0, 0.0, "head centred"},       {yaw, 0.0, "head turned left"},
                            {-yaw, 0.0, "head turned right"}, {0.0, 0.0, "head centred"},
                            {0.0, pitch, "head nodded"},      {0.0, 0.0, "head centred"}};
  const int n = static_cast<int>(std::size(poses));
  CalibrationLog log;
  motion_.wakeUp();
  foot_q_head_.clear();
  const double t_begin = clock_.Now();
  for (int i = 0; i < n; ++i) {
    if (cancelled && cancelled()) {
      motion_.stopMove();
      return kCancelled;
    }
    if (progress) progress({static_cast<double>(i) / n, std::string("moving: ") + poses[i].step});
    if (Status s = MoveHead(poses[i].yaw, poses[i].pitch, cancelled); !s.ok) {
      motion_.stopMove();
      return Error{s.message};
    }
    if (progress) progress({(i + 0.5) / n, std::string("recording: ") + poses[i].step});
    auto station = RecordStation(/*with_floor=*/true, cancelled);
    if (!station) {
      motion_.stopMove();
      return Error{station.error()};
    }
    log.stations.push_back(*station);
  }
  // Yaw transitions 0->1, 1->2; pitch transitions 3->4, 4->5 (station 3 re-centres).
  log.transitions = {{0, 1, TransitionKind::kRotation},
                     {1, 2, TransitionKind::kRotation},
                     {3, 4, TransitionKind::kRotation},
                     {4, 5, TransitionKind::kRotation}};
  log.encoder_lag = MeasureEncoderLag(t_begin, clock_.Now());
  if (progress) progress({1.0, "recorded"});
  return log;
}

Result<CalibrationLog> CalibrationMotions::RunHorizontal(const ProgressCallback& progress,
                                                         const CancelCheck& cancelled) {
  struct BaseMove {
    double x, theta;
    const char* step;
    TransitionKind kind;
  };
  const BaseMove moves[] = {
      {0.0, options_.spin_angle_rad, "spinning in place (1/2)", TransitionKind::kRotation},
      {0.0, options_.spin_angle_rad, "spinning in place (2/2)", TransitionKind::kRotation},
      {options_.drive_distance_m, 0.0, "driving forward (1/2)", TransitionKind::kTranslation},
      {options_.drive_distance_m, 0.0, "driving forward (2/2)", TransitionKind::kTranslation}};
  const int n = static_cast<int>(std::size(moves)) + 1;
  CalibrationLog log;
  motion_.wakeUp();
  motion_.angleInterpolationWithSpeed({"HeadYaw", "HeadPitch"}, {0.0, 0.0},
                                      options_.head_speed_fraction);
  for (int i = 0; i < n; ++i) {
    if (cancelled && cancelled()) {
      motion_.stopMove();
      return kCancelled;
    }
    if (i > 0) {
      const BaseMove& m = moves[i - 1];
      if (progress) progress({static_cast<double>(i) / n, m.step});
      if (!motion_.moveTo(m.x, 0.0, m.theta)) {
        motion_.stopMove();
        if (cancelled && cancelled()) return kCancelled;
        return Error{std::string("the base could not finish: ") + m.step +
                     " (obstacle or stopped)"};
      }
      log.transitions.push_back(
          {static_cast<std::size_t>(i - 1), static_cast<std::size_t>(i), m.kind});
    }
    if (progress)
      progress({(i + 0.5) / n, "recording floor sample " + std::to_string(i + 1) + "/5"});
    auto station = RecordStation(/*with_floor=*/true, cancelled);
    if (!station) {
      motion_.stopMove();
      return Error{station.error()};
    }
    log.stations.push_back(*station);
  }
  if (progress) progress({1.0, "recorded"});
  return log;
}

}  // namespace holonav::behavior
