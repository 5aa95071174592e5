#include "localization/localizer.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/rigid_transform.h"
#include "localization/floor_correction.h"

namespace holonav::localization {

using Eigen::Isometry3d;
using Eigen::Vector3d;

const char* StateName(LocalizationState state) {
  switch (state) {
    case LocalizationState::kInitializing:
      return "initializing";
    case LocalizationState::kOk:
      return "ok";
    case LocalizationState::kSuspect:
      return "suspect";
    case LocalizationState::kLost:
      return "lost";
  }
  return "lost";
}

Status LocalizerOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(stale_after_s)) return Status::Failure("localizer stale_after_s must be > 0");
  if (!positive(jump_position_m)) return Status::Failure("localizer jump_position_m must be > 0");
  if (!positive(jump_yaw_rad)) return Status::Failure("localizer jump_yaw_rad must be > 0");
  if (!(suspect_hold_s >= 0.0)) return Status::Failure("localizer suspect_hold_s must be >= 0");
  if (!positive(robot_buffer_s)) return Status::Failure("localizer robot_buffer_s must be > 0");
  if (!positive(max_wait_s)) return Status::Failure("localizer max_wait_s must be > 0");
  if (!positive(reanchor_distance_m))
    return Status::Failure("localizer reanchor_distance_m must be > 0");
  if (!(clock.transport_latency_s >= 0.0))
    return Status::Failure("transport_latency_s must be >= 0");
  if (!positive(lag.max_lag_s) || lag.max_lag_s > 1.0)
    return Status::Failure("max_lag_s must be in (0, 1] s");
  if (!(lag.min_lag_s >= -1.0 && lag.min_lag_s < lag.max_lag_s))
    return Status::Failure("min_lag_s must be in [-1 s, max_lag_s)");
  return Status::Ok();
}

Localizer::Localizer(const Isometry3d& head_T_device, const LocalizerOptions& options)
    : options_(options),
      device_T_head_(head_T_device.inverse(Eigen::Isometry)),
      clock_(options.clock),
      lag_(options.lag) {}

void Localizer::SetMapTWorld(const Isometry3d& map_T_world, const Vector3d& anchor_in_world) {
  map_T_world_ = map_T_world;
  anchor_in_world_ = anchor_in_world;
}

void Localizer::AddRobotSample(const RobotSample& sample) {
  ++counters_.robot_in;
  const auto later = [](const RobotSample& a, double t) { return a.stamp < t; };
  if (!robot_.empty() && sample.stamp <= robot_.back().stamp) {
    const auto it = std::lower_bound(robot_.begin(), robot_.end(), sample.stamp, later);
    if (it != robot_.end() && it->stamp == sample.stamp) {
      ++counters_.duplicates;
      return;
    }
    ++counters_.out_of_order;  // late but still useful: kept in order
    robot_.insert(it, sample);
  } else {
    robot_.push_back(sample);
    lag_.AddEncoders(sample.stamp,
                     geometry::RotationOf(sample.head_T_foot.inverse(Eigen::Isometry)));
  }
  while (robot_.size() > 2 &&
         robot_.front().stamp < robot_.back().stamp - options_.robot_buffer_s) {
    robot_.pop_front();
  }
}

void Localizer::AddDeviceSample(const DeviceSample& sample) {
  ++counters_.device_in;
  if (sample.stamp == last_device_stamp_) {
    ++counters_.duplicates;
    return;
  }
  if (sample.stamp < last_device_stamp_) {
    ++counters_.out_of_order;  // a stale pose must not move the robot back in time
    return;
  }
  last_device_stamp_ = sample.stamp;
  last_received_ = sample.received;
  last_tracking_ok_ = sample.tracking_ok;
  clock_.Add(sample.stamp, sample.received);
  if (sample.tracking_ok) {
    lag_.AddDevice(sample.stamp, clock_.Offset().value_or(0.0),
                   geometry::RotationOf(sample.world_T_device),
                   BaseYawRate(clock_.ToRobotTime(sample.stamp)));
  }
  const Vector3d offset = sample.world_T_device.translation() - anchor_in_world_;
  distance_from_anchor_ = offset.head<2>().norm();
  pending_.push_back(sample);
}

double Localizer::BaseYawRate(double t) const {
  constexpr double kSpan = 0.05;
  const auto before = RobotAt(t - kSpan),
             after = RobotAt(std::min(t, robot_.empty() ? t : robot_.back().stamp));
  if (!before || !after || after->stamp - before->stamp < 0.5 * kSpan) return 0.0;
  const Isometry3d motion = before->odom_T_foot.inverse(Eigen::Isometry) * after->odom_T_foot;
  return geometry::YawOnFloor(motion).value_or(0.0) / (after->stamp - before->stamp);
}

std::optional<RobotSample> Localizer::RobotAt(double t) const {
  if (robot_.empty() || t < robot_.front().stamp || t > robot_.back().stamp) return std::nullopt;
  const auto it =
      std::lower_bound(robot_.begin(), robot_.end(), t,
                       [](const RobotSample& a, double time) { return a.stamp < time; });
  if (it == robot_.begin()) return *it;
  const RobotSample& b = *it;
  const RobotSample& a = *(it - 1);
  RobotSample r;
  r.stamp = t;
  r.head_T_foot =
      geometry::InterpolateStamped({a.stamp, a.head_T_foot}, {b.stamp, b.head_T_foot}, t);
  r.odom_T_foot =
      geometry::InterpolateStamped({a.stamp, a.odom_T_foot}, {b.stamp, b.odom_T_foot}, t);
  return r;
}

std::vector<FootPose> Localizer::TakeReady() {
  std::vector<FootPose> ready;
  while (!pending_.empty()) {
    const DeviceSample& sample = pending_.front();
    const double t = clock_.ToRobotTime(sample.stamp);
    const double lag = options_.lag_compensation ? lag_.Lag().value_or(0.0) : 0.0;
    const double t_joints = t + lag;
    // The encoders must reach kSpeedSpan past the instant (the start-up check's speed).
    if (robot_.empty() || robot_.back().stamp < t_joints + kSpeedSpan) {
      // Wait for the encoders to reach the instant, unless they never will.
      const double newest = robot_.empty() ? -1e300 : robot_.back().stamp;
      if (newest - sample.received > options_.max_wait_s) {
        ++counters_.no_robot_data;
        pending_.pop_front();
        continue;
      }
      break;
    }
    const auto joints = RobotAt(t_joints);
    const auto odometry = RobotAt(t);
    if (!joints || !odometry) {  // older than the buffer
      ++counters_.no_robot_data;
      pending_.pop_front();
      continue;
    }
    FootPose pose;
    pose.robot_time = t;
    pose.device_stamp = sample.stamp;
    const Isometry3d& world_T_device = sample.world_T_device;
    Isometry3d device_T_foot = device_T_head_ * joints->head_T_foot;
    if (options_.floor_correction) {
      const Vector3d up_in_device = world_T_device.rotation().transpose() * Vector3d::UnitZ();
      pose.tilt_corrected_rad =
          FloorCorrectionAngle(device_T_head_, joints->head_T_foot, up_in_device);
      device_T_foot = FloorCorrectedDeviceTFoot(device_T_head_, joints->head_T_foot, up_in_device,
                                                options_.tilt_pivot_in_foot);
    }
    pose.map_T_foot = map_T_world_ * world_T_device * device_T_foot;
    pose.odom_T_foot = odometry->odom_T_foot;
    pose.x = pose.map_T_foot.translation().x();
    pose.y = pose.map_T_foot.translation().y();
    pose.yaw = geometry::YawOnFloor(pose.map_T_foot).value_or(previous_ ? previous_->yaw : 0.0);

    // Health of this pose.
    if (!sample.tracking_ok) {
      pose.state = LocalizationState::kLost;
      pose.reason = "HoloLens tracking lost";
    } else {
      if (previous_ && previous_odom_T_foot_ && previous_->state != LocalizationState::kLost) {
        const Isometry3d device_motion =
            previous_->map_T_foot.inverse(Eigen::Isometry) * pose.map_T_foot;
        const Isometry3d odom_motion =
            previous_odom_T_foot_->inverse(Eigen::Isometry) * odometry->odom_T_foot;
        const Isometry3d disagreement = odom_motion.inverse(Eigen::Isometry) * device_motion;
        const double gap = std::max(0.0, t - previous_->robot_time);
        const double moved = disagreement.translation().head<2>().norm();
        const double turned = std::abs(geometry::YawOnFloor(disagreement).value_or(0.0));
        if (moved > options_.jump_position_m + 0.05 * gap ||
            turned > options_.jump_yaw_rad + 0.05 * gap) {
          ++counters_.jumps;
          std::ostringstream reason;
          reason.precision(2);
          reason << std::fixed << "jump of " << moved << " m, " << turned * 180.0 / M_PI
                 << " deg against odometry (relocalisation or anchor switch)";
          suspect_reason_ = reason.str();
          suspect_until_ = t + options_.suspect_hold_s;
        }
      }
      if (t < suspect_until_) {
        pose.state = LocalizationState::kSuspect;
        pose.reason = suspect_reason_;
      } else if (std::string why = InitializingReason(t, t_joints); !why.empty()) {
        pose.state = LocalizationState::kInitializing;
        pose.reason = std::move(why);
      } else {
        pose.state = LocalizationState::kOk;
      }
    }
    previous_ = pose;
    previous_odom_T_foot_ = odometry->odom_T_foot;
    ++counters_.emitted;
    ready.push_back(pose);
    pending_.pop_front();
  }
  return ready;
}

std::string Localizer::InitializingReason(double t, double t_joints) const {
  if (!clock_.Backed()) return "clock offset: too few HoloLens stamps yet";
  if (!options_.lag_compensation) return "";
  // How fast head_T_foot changes at the joints' instant, from the encoders over ±kSpeedSpan
  // (the pose waits for them: TakeReady): its rotation (rad/s) and the foot's speed in the head
  // frame (m/s). A span, not neighbouring samples, so that the encoders' noise does not pass for
  // motion; centred, so that an accelerating head is not seen late. A lag error δ moves
  // head_T_foot by δ times these, to first order.
  const auto before = RobotAt(t_joints - kSpeedSpan), after = RobotAt(t_joints + kSpeedSpan);
  if (!before || !after) return "head speed unknown: no encoder data around this pose";
  const double angular_speed = geometry::AngleBetween(geometry::RotationOf(before->head_T_foot),
                                                      geometry::RotationOf(after->head_T_foot)) /
                               (2 * kSpeedSpan);
  const double foot_speed =
      (after->head_T_foot.translation() - before->head_T_foot.translation()).norm() /
      (2 * kSpeedSpan);
  // The 3σ lag error; with no estimate at all the lag is within the search range.
  const double lag_error_s =
      std::min(3.0 * lag_.LagSigma(t), options_.lag.max_lag_s - options_.lag.min_lag_s);
  double error_rad = lag_error_s * angular_speed;
  double error_m = lag_error_s * foot_speed;
  if (lag_error_s > kSpeedSpan) {
    // Beyond the speed's span, first order is not a bound (the lag error is as long as part of
    // a swing: at its end the speed is zero, the move over ±lag_error is not): how far
    // head_T_foot moves to instants within ±lag_error, every kSpeedSpan. Each instant's
    // head_T_foot is the mean over ±kSpeedSpan (the encoders' noise would otherwise pass for a
    // move: two 2 mrad readings differ by ~1 cm at the foot), and instants past the newest
    // encoders are carried on from there at the last speed.
    const double oldest = robot_.front().stamp + kSpeedSpan;
    const double newest = robot_.back().stamp - kSpeedSpan;
    const auto centre = RobotAt(t_joints);
    if (!centre || newest < oldest || t_joints - lag_error_s < oldest - kSpeedSpan)
      return "head speed unknown: no encoder data around this pose";
    const Eigen::Quaterniond reference = geometry::RotationOf(centre->head_T_foot);
    // (rotation vector relative to `reference`, foot position in the head frame), averaged.
    auto mean_at = [&](double instant) {
      std::pair<Vector3d, Vector3d> mean(Vector3d::Zero(), Vector3d::Zero());
      for (int k = -2; k <= 2; ++k) {
        const auto r = RobotAt(
            std::clamp(instant + 0.5 * k * kSpeedSpan, oldest - kSpeedSpan, newest + kSpeedSpan));
        mean.first += geometry::ToRotationVector(reference.conjugate() *
                                                 geometry::RotationOf(r->head_T_foot)) /
                      5.0;
        mean.second += r->head_T_foot.translation() / 5.0;
      }
      return mean;
    };
    const auto at = mean_at(std::clamp(t_joints, oldest, newest));
    const auto last_before = mean_at(newest - kSpeedSpan), last = mean_at(newest);
    const double last_rad_s = (last.first - last_before.first).norm() / kSpeedSpan;
    const double last_m_s = (last.second - last_before.second).norm() / kSpeedSpan;
    const int steps = static_cast<int>(std::ceil(2 * lag_error_s / kSpeedSpan));
    for (int k = 0; k <= steps; ++k) {
      const double instant = t_joints - lag_error_s + 2 * lag_error_s * k / steps;
      const double beyond = std::max(0.0, instant - newest);
      const auto then = mean_at(std::clamp(instant, oldest, newest));
      error_rad = std::max(error_rad, (then.first - at.first).norm() + beyond * last_rad_s);
      error_m = std::max(error_m, (then.second - at.second).norm() + beyond * last_m_s);
    }
  }
  if (error_rad > options_.max_lag_error_rad || error_m > options_.max_lag_error_m) {
    std::ostringstream reason;
    reason.precision(1);
    reason << std::fixed << "encoder lag not yet measured well enough: ±" << 1000.0 * lag_error_s
           << " ms while the head turns at " << angular_speed << " rad/s";
    return reason.str();
  }
  return "";
}

Localizer::Health Localizer::HealthAt(double now) const {
  if (last_received_ < -1e299)
    return {LocalizationState::kInitializing, "waiting for the HoloLens"};
  const double age = now - last_received_;
  if (age > options_.stale_after_s) {
    std::ostringstream reason;
    reason << "stale: no HoloLens pose for " << static_cast<int>(std::lround(age * 1000.0))
           << " ms";
    return {LocalizationState::kLost, reason.str()};
  }
  if (!last_tracking_ok_) return {LocalizationState::kLost, "HoloLens tracking lost"};
  if (!previous_) return {LocalizationState::kInitializing, "waiting for robot data"};
  if (previous_->state == LocalizationState::kInitializing)
    return {LocalizationState::kInitializing, previous_->reason};
  if (previous_->robot_time < suspect_until_) return {LocalizationState::kSuspect, suspect_reason_};
  return {LocalizationState::kOk, ""};
}

}  // namespace holonav::localization
