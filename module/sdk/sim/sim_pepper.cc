#include "sdk/sim/sim_pepper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "geometry/rigid_transform.h"

namespace holonav::sim {

using geometry::WrapAngle;

namespace {

constexpr double kHistorySlackS = 0.5;  ///< history kept beyond the lag

double WallSeconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

Status SimPepperOptions::Validate() const {
  auto bad = [](const std::string& name, const std::string& rule) {
    return Status::Failure("simulated Pepper option " + name + " must be " + rule);
  };
  if (!InRange(physics_dt_s, 1e-4, 0.05)) return bad("physics_dt_s", "in [0.0001, 0.05] s");
  if (!InRange(time_scale, 0.0, 1000.0)) return bad("time_scale", "in [0, 1000]");
  if (!InRange(servo_time_constant_s, physics_dt_s, 1.0)) {
    return bad("servo_time_constant_s", "in [physics_dt_s, 1] s");
  }
  if (!InRange(encoder_lag_s, 0.0, 0.5)) return bad("encoder_lag_s", "in [0, 0.5] s");
  if (!InRange(encoder_noise_rad, 0.0, 0.1)) return bad("encoder_noise_rad", "in [0, 0.1] rad");
  if (encoder_bits < 4 || encoder_bits > 24) return bad("encoder_bits", "in [4, 24]");
  if (!InRange(sway_gain_s2, 0.0, 0.01)) return bad("sway_gain_s2", "in [0, 0.01] rad s^2");
  if (!InRange(sway_filter_s, physics_dt_s, 1.0)) return bad("sway_filter_s", "in [dt, 1] s");
  if (!InRange(max_linear_speed, 1e-3, kHardCapLinearSpeed)) {
    return bad("max_linear_speed", "in (0, 0.55] m/s (Pepper's hard cap)");
  }
  if (!InRange(max_angular_speed, 1e-3, kHardCapAngularSpeed)) {
    return bad("max_angular_speed", "in (0, 2.0] rad/s (Pepper's hard cap)");
  }
  if (!InRange(max_linear_accel, 1e-3, 10.0)) return bad("max_linear_accel", "in (0, 10] m/s^2");
  if (!InRange(max_angular_accel, 1e-3, 20.0)) {
    return bad("max_angular_accel", "in (0, 20] rad/s^2");
  }
  if (!InRange(odom_slip_linear, 0.0, 0.5)) return bad("odom_slip_linear", "in [0, 0.5]");
  if (!InRange(odom_slip_angular, 0.0, 0.5)) return bad("odom_slip_angular", "in [0, 0.5]");
  if (!InRange(slip_correlation_s, 0.01, 1e6)) return bad("slip_correlation_s", "> 0");
  if (!InRange(robot_radius_m, 0.0, 2.0)) return bad("robot_radius_m", "in [0, 2] m");
  if (!initial_map_pose.allFinite()) return bad("initial_map_pose", "finite");
  return Status::Ok();
}

SimPepper::SimPepper(const SimPepperOptions& options, SimMemory& memory)
    : options_(options), memory_(memory), rng_(options.seed), map_pose_(options.initial_map_pose) {
  for (auto& joint : joints_) joint.speed_limit = 0.0;
  slip_ = Eigen::Vector3d(options_.odom_slip_linear * unit_normal_(rng_),
                          options_.odom_slip_linear * unit_normal_(rng_),
                          options_.odom_slip_angular * unit_normal_(rng_));
  history_.emplace_back(now_, q_true_);
}

// ---------------------------------------------------------------- joints

Joint SimPepper::CheckedJoint(const std::string& name) const {
  const auto joint = JointFromName(name);
  if (!joint) throw std::invalid_argument("ALMotion: unknown joint name \"" + name + "\"");
  return *joint;
}

std::vector<Joint> SimPepper::ExpandNames(const std::vector<std::string>& names) const {
  std::vector<Joint> joints;
  for (const std::string& name : names) {
    if (name == "Body") {
      for (int i = 0; i < kNumJoints; ++i) joints.push_back(static_cast<Joint>(i));
    } else if (name == "Head") {
      joints.push_back(kHeadYaw);
      joints.push_back(kHeadPitch);
    } else {
      joints.push_back(CheckedJoint(name));
    }
  }
  return joints;
}

void SimPepper::wakeUp() {
  awake_ = true;
  memory_.raiseEvent("robotIsWakeUp", true);
}

void SimPepper::rest() {
  stopMove();
  for (auto& joint : joints_) {
    joint.keyframes.clear();
    joint.speed_limit = 0.0;
  }
  awake_ = false;
  memory_.raiseEvent("robotIsWakeUp", false);
}

void SimPepper::setStiffnesses(const std::vector<std::string>& names,
                               const std::vector<double>& stiffnesses) {
  const std::vector<Joint> joints = ExpandNames(names);
  if (stiffnesses.size() != 1 && stiffnesses.size() != joints.size()) {
    throw std::invalid_argument("ALMotion.setStiffnesses: names and stiffnesses differ in size");
  }
  // Stiffness is modelled as on/off: a joint without stiffness does not follow commands.
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const double s = stiffnesses.size() == 1 ? stiffnesses[0] : stiffnesses[i];
    if (s <= 0.0) joints_[joints[i]].speed_limit = 0.0;
  }
  if (names.size() == 1 && names[0] == "Body" && stiffnesses[0] > 0.0) awake_ = true;
}

void SimPepper::setAngles(const std::vector<std::string>& names, const std::vector<double>& angles,
                          double fraction_max_speed) {
  const std::vector<Joint> joints = ExpandNames(names);
  if (angles.size() != joints.size()) {
    throw std::invalid_argument("ALMotion.setAngles: names and angles differ in size");
  }
  if (!(fraction_max_speed > 0.0 && fraction_max_speed <= 1.0)) {
    throw std::invalid_argument("ALMotion.setAngles: fractionMaxSpeed must be in (0, 1]");
  }
  if (!awake_) return;  // no stiffness: the joints stay where they are
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const JointSpec& spec = kJointSpecs[joints[i]];
    JointState& joint = joints_[joints[i]];
    joint.keyframes.clear();
    joint.target = std::clamp(angles[i], spec.min_rad, spec.max_rad);
    joint.speed_limit = fraction_max_speed * spec.max_speed_rad_s;
  }
}

void SimPepper::angleInterpolation(const std::vector<std::string>& names,
                                   const std::vector<std::vector<double>>& angles,
                                   const std::vector<std::vector<double>>& times,
                                   bool is_absolute) {
  const std::vector<Joint> joints = ExpandNames(names);
  if (angles.size() != joints.size() || times.size() != joints.size()) {
    throw std::invalid_argument("ALMotion.angleInterpolation: names, angles, times differ in size");
  }
  if (!awake_) return;
  double end_time = now_;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (angles[i].size() != times[i].size() || angles[i].empty()) {
      throw std::invalid_argument("ALMotion.angleInterpolation: angle and time lists differ");
    }
    const JointSpec& spec = kJointSpecs[joints[i]];
    JointState& joint = joints_[joints[i]];
    joint.keyframes.clear();
    joint.keyframes.emplace_back(now_, q_true_[joints[i]]);
    double previous_time = 0.0;
    for (std::size_t k = 0; k < times[i].size(); ++k) {
      if (!(times[i][k] > previous_time)) {
        throw std::invalid_argument("ALMotion.angleInterpolation: times must increase from > 0");
      }
      previous_time = times[i][k];
      const double base = is_absolute ? 0.0 : joint.target;
      joint.keyframes.emplace_back(now_ + times[i][k],
                                   std::clamp(base + angles[i][k], spec.min_rad, spec.max_rad));
    }
    joint.speed_limit = spec.max_speed_rad_s;
    end_time = std::max(end_time, joint.keyframes.back().first);
  }
  StepUntil([&] { return now_ >= end_time; }, end_time - now_ + 1.0);
}

void SimPepper::angleInterpolationWithSpeed(const std::vector<std::string>& names,
                                            const std::vector<double>& target_angles,
                                            double max_speed_fraction) {
  setAngles(names, target_angles, max_speed_fraction);
  if (!awake_) return;
  const std::vector<Joint> joints = ExpandNames(names);
  StepUntil(
      [&] {
        for (Joint j : joints) {
          if (std::abs(q_true_[j] - joints_[j].target) > 1e-3 || std::abs(q_velocity_[j]) > 1e-2) {
            return false;
          }
        }
        return true;
      },
      30.0);
}

void SimPepper::killTasksUsingResources(const std::vector<std::string>& names) {
  for (Joint j : ExpandNames(names)) {
    joints_[j].keyframes.clear();
    joints_[j].target = q_true_[j];
  }
  stopped_early_ = true;  // a blocking interpolation in progress returns
}

std::vector<double> SimPepper::getAngles(const std::vector<std::string>& names, bool use_sensors) {
  const std::vector<Joint> joints = ExpandNames(names);
  std::vector<double> angles;
  for (Joint j : joints) angles.push_back(use_sensors ? EncoderReading(j) : q_true_[j]);
  return angles;
}

double SimPepper::EncoderReading(Joint joint) {
  // True angle at now - lag, interpolated in the history.
  const double t = now_ - options_.encoder_lag_s;
  double angle = history_.front().second[joint];
  for (std::size_t i = 1; i < history_.size(); ++i) {
    if (history_[i].first >= t) {
      const auto& [t0, q0] = history_[i - 1];
      const auto& [t1, q1] = history_[i];
      const double s = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 1.0;
      angle = q0[joint] + s * (q1[joint] - q0[joint]);
      break;
    }
    angle = history_[i].second[joint];
  }
  angle += options_.encoder_noise_rad * unit_normal_(rng_);
  const double count = 2.0 * M_PI / std::ldexp(1.0, options_.encoder_bits);
  return std::round(angle / count) * count;
}

void SimPepper::StepJoints(double dt) {
  Eigen::Vector2d head_accel;
  for (int i = 0; i < kNumJoints; ++i) {
    JointState& joint = joints_[i];
    if (!joint.keyframes.empty()) {
      while (joint.keyframes.size() >= 2 && joint.keyframes[1].first <= now_) {
        joint.keyframes.pop_front();
      }
      if (joint.keyframes.size() == 1) {
        joint.target = joint.keyframes.front().second;
        if (now_ >= joint.keyframes.front().first) joint.keyframes.clear();
      } else {
        const auto& [t0, a0] = joint.keyframes[0];
        const auto& [t1, a1] = joint.keyframes[1];
        joint.target = a0 + (a1 - a0) * (now_ - t0) / (t1 - t0);
      }
    }
    const double previous_velocity = q_velocity_[i];
    double velocity = (joint.target - q_true_[i]) / options_.servo_time_constant_s;
    velocity = std::clamp(velocity, -joint.speed_limit, joint.speed_limit);
    const JointSpec& spec = kJointSpecs[i];
    const double next = std::clamp(q_true_[i] + velocity * dt, spec.min_rad, spec.max_rad);
    q_velocity_[i] = (next - q_true_[i]) / dt;
    q_true_[i] = next;
    if (i == kHeadYaw) head_accel[0] = (q_velocity_[i] - previous_velocity) / dt;
    if (i == kHeadPitch) head_accel[1] = (q_velocity_[i] - previous_velocity) / dt;
  }
  // Torso sway: the hips give way in proportion to the (low-passed) head acceleration.
  head_accel_filtered_ += (head_accel - head_accel_filtered_) * (dt / options_.sway_filter_s);
  sway_ = options_.sway_gain_s2 * head_accel_filtered_;  // roll <- yaw accel, pitch <- pitch

  history_.emplace_back(now_, q_true_);
  while (history_.size() > 2 &&
         history_[1].first < now_ - options_.encoder_lag_s - kHistorySlackS) {
    history_.pop_front();
  }
}

Eigen::Isometry3d SimPepper::TrueFootTHead() const {
  JointAngles q = q_true_;
  q[kHipRoll] += sway_[0];
  q[kHipPitch] += sway_[1];
  return TorsoTFoot(q).inverse(Eigen::Isometry) * TorsoTHead(q);
}

Eigen::Isometry3d SimPepper::MeasuredHeadTFoot() {
  JointAngles q;
  for (int i = 0; i < kNumJoints; ++i) q[i] = EncoderReading(static_cast<Joint>(i));
  return HeadTFoot(q);
}

// ---------------------------------------------------------------- base

void SimPepper::move(double vx, double vy, double wz) {
  if (!std::isfinite(vx) || !std::isfinite(vy) || !std::isfinite(wz)) {
    throw std::invalid_argument("ALMotion.move: velocities must be finite");
  }
  move_to_goal_odom_.reset();
  if (!awake_) return;
  Eigen::Vector2d linear(vx, vy);
  if (linear.norm() > options_.max_linear_speed) {
    linear *= options_.max_linear_speed / linear.norm();
  }
  velocity_command_ =
      Eigen::Vector3d(linear.x(), linear.y(),
                      std::clamp(wz, -options_.max_angular_speed, options_.max_angular_speed));
  move_active_ = velocity_command_.norm() > 0.0 || velocity_.norm() > 0.0;
}

bool SimPepper::moveTo(double x, double y, double theta) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(theta)) {
    throw std::invalid_argument("ALMotion.moveTo: target must be finite");
  }
  if (!awake_) return false;
  const double c = std::cos(odom_pose_.z());
  const double s = std::sin(odom_pose_.z());
  move_to_goal_odom_ =
      Eigen::Vector3d(odom_pose_.x() + c * x - s * y, odom_pose_.y() + s * x + c * y,
                      WrapAngle(odom_pose_.z() + theta));
  move_active_ = true;
  const double timeout = std::hypot(x, y) / 0.05 + std::abs(theta) / 0.05 + 10.0;
  return StepUntil([&] { return !move_to_goal_odom_.has_value(); }, timeout);
}

void SimPepper::stopMove() {
  move_to_goal_odom_.reset();
  velocity_command_.setZero();
  stopped_early_ = true;
}

bool SimPepper::moveIsActive() { return move_active_; }

std::vector<double> SimPepper::getRobotPosition(bool /*use_sensors*/) {
  // The robot only knows its odometry: both modes return it.
  return {odom_pose_.x(), odom_pose_.y(), odom_pose_.z()};
}

std::vector<double> SimPepper::getRobotVelocity() {
  return {velocity_.x(), velocity_.y(), velocity_.z()};
}

Eigen::Isometry3d SimPepper::OdomTFoot() const {
  return geometry::FromPlanar(odom_pose_.x(), odom_pose_.y(), odom_pose_.z());
}

Eigen::Isometry3d SimPepper::TrueMapTFoot() const {
  return geometry::FromPlanar(map_pose_.x(), map_pose_.y(), map_pose_.z());
}

std::vector<double> SimPepper::getTransform(const std::string& name, sdk::Space space,
                                            bool use_sensors) {
  JointAngles q = q_true_;
  if (use_sensors) {
    for (int i = 0; i < kNumJoints; ++i) q[i] = EncoderReading(static_cast<Joint>(i));
  }
  Eigen::Isometry3d torso_T_link;
  if (name == "Head") {
    torso_T_link = TorsoTHead(q);
  } else if (name == "Torso") {
    torso_T_link = Eigen::Isometry3d::Identity();
  } else {
    throw std::invalid_argument("ALMotion.getTransform: unknown link \"" + name + "\"");
  }
  Eigen::Isometry3d result;
  switch (space) {
    case sdk::Space::kTorso:
      result = torso_T_link;
      break;
    case sdk::Space::kRobot:
      result = TorsoTFoot(q).inverse(Eigen::Isometry) * torso_T_link;
      break;
    case sdk::Space::kWorld:
      result = OdomTFoot() * TorsoTFoot(q).inverse(Eigen::Isometry) * torso_T_link;
      break;
    default:
      throw std::invalid_argument("ALMotion.getTransform: unknown space");
  }
  std::vector<double> row_major(16);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) row_major[4 * r + c] = result.matrix()(r, c);
  }
  return row_major;
}

bool SimPepper::Collides(double x, double y) const {
  if (!options_.is_occupied) return false;
  if (options_.is_occupied(x, y)) return true;
  const double r = options_.robot_radius_m;
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * M_PI * k / 16.0;
    if (options_.is_occupied(x + r * std::cos(a), y + r * std::sin(a))) return true;
  }
  return false;
}

void SimPepper::StepBase(double dt) {
  Eigen::Vector3d command = velocity_command_;
  if (move_to_goal_odom_) {
    // moveTo's controller works on odometry (the robot cannot see the truth).
    const Eigen::Vector3d& goal = *move_to_goal_odom_;
    const double c = std::cos(odom_pose_.z());
    const double s = std::sin(odom_pose_.z());
    const Eigen::Vector2d world_error(goal.x() - odom_pose_.x(), goal.y() - odom_pose_.y());
    const Eigen::Vector2d error(c * world_error.x() + s * world_error.y(),
                                -s * world_error.x() + c * world_error.y());
    const double yaw_error = WrapAngle(goal.z() - odom_pose_.z());
    const double distance = error.norm();
    if (distance < 0.005 && std::abs(yaw_error) < 0.005) {
      move_to_goal_odom_.reset();
      command.setZero();
    } else {
      // Trapezoidal profile: the speed from which the base can still brake in time.
      const double v = std::min(options_.max_linear_speed,
                                std::sqrt(2.0 * options_.max_linear_accel * distance));
      const double w = std::min(options_.max_angular_speed,
                                std::sqrt(2.0 * options_.max_angular_accel * std::abs(yaw_error)));
      const Eigen::Vector2d linear =
          distance > 1e-9 ? Eigen::Vector2d(error / distance * v) : Eigen::Vector2d::Zero();
      command = Eigen::Vector3d(linear.x(), linear.y(), std::copysign(w, yaw_error));
      command.head<2>() =
          command.head<2>().cwiseMin(error.cwiseAbs() / dt).cwiseMax(-error.cwiseAbs() / dt);
      if (std::abs(command.z()) * dt > std::abs(yaw_error)) command.z() = yaw_error / dt;
    }
  }
  // Acceleration limits.
  Eigen::Vector2d dv = command.head<2>() - velocity_.head<2>();
  const double max_dv = options_.max_linear_accel * dt;
  if (dv.norm() > max_dv) dv *= max_dv / dv.norm();
  velocity_.head<2>() += dv;
  const double max_dw = options_.max_angular_accel * dt;
  velocity_.z() += std::clamp(command.z() - velocity_.z(), -max_dw, max_dw);
  if (velocity_.norm() < 1e-9 && command.norm() == 0.0) {
    velocity_.setZero();
    move_active_ = move_to_goal_odom_.has_value();
    return;
  }
  move_active_ = true;

  // True motion, robot-frame velocity integrated at the mid-step heading.
  const double mid_yaw = map_pose_.z() + 0.5 * velocity_.z() * dt;
  Eigen::Vector3d next = map_pose_;
  next.x() += (std::cos(mid_yaw) * velocity_.x() - std::sin(mid_yaw) * velocity_.y()) * dt;
  next.y() += (std::sin(mid_yaw) * velocity_.x() + std::cos(mid_yaw) * velocity_.y()) * dt;
  next.z() = WrapAngle(next.z() + velocity_.z() * dt);
  if (Collides(next.x(), next.y())) {
    ++collisions_;
    velocity_.setZero();
    velocity_command_.setZero();
    move_to_goal_odom_.reset();
    move_active_ = false;
    stopped_early_ = true;
    memory_.raiseEvent("ALMotion/MoveFailed",
                       {{"cause", "collision"}, {"x", map_pose_.x()}, {"y", map_pose_.y()}});
    return;
  }
  map_pose_ = next;

  // Odometry: the same motion seen through a slowly varying scale error (slip).
  const double a = dt / options_.slip_correlation_s;
  const Eigen::Vector3d sigma(options_.odom_slip_linear, options_.odom_slip_linear,
                              options_.odom_slip_angular);
  for (int i = 0; i < 3; ++i) {
    slip_[i] += -a * slip_[i] + sigma[i] * std::sqrt(2.0 * a) * unit_normal_(rng_);
  }
  const Eigen::Vector3d measured = velocity_.cwiseProduct(Eigen::Vector3d::Ones() + slip_);
  const double odom_mid_yaw = odom_pose_.z() + 0.5 * measured.z() * dt;
  odom_pose_.x() +=
      (std::cos(odom_mid_yaw) * measured.x() - std::sin(odom_mid_yaw) * measured.y()) * dt;
  odom_pose_.y() +=
      (std::sin(odom_mid_yaw) * measured.x() + std::cos(odom_mid_yaw) * measured.y()) * dt;
  odom_pose_.z() = WrapAngle(odom_pose_.z() + measured.z() * dt);
}

// ---------------------------------------------------------------- time

namespace {
/// How far (robot seconds) paced simulation may fall behind the wall clock before robot time is
/// slowed instead: at --fast's ten times the wall clock, a 16 ms stall of the host would
/// otherwise be raced through as 160 ms of robot time, beyond the service's 150 ms stale limit
/// for the device's poses (which travel on the wall clock).
constexpr double kMaxPacingLagRobotS = 0.02;
}  // namespace

void SimPepper::Step() {
  const double dt = options_.physics_dt_s;
  now_ += dt;
  StepJoints(dt);
  StepBase(dt);
  for (const auto& listener : listeners_) listener(now_);
  if (options_.real_time || options_.time_scale > 0.0) {
    const double scale = options_.real_time ? 1.0 : options_.time_scale;
    const double wall = WallSeconds();
    if (wall_start_ < 0.0) wall_start_ = wall - now_ / scale;
    const double ahead = (wall_start_ + now_ / scale) - wall;
    if (ahead > 0.0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
    } else if (ahead < -kMaxPacingLagRobotS / scale) {
      // The host stalled (a loaded machine): robot time slows down instead of racing to catch
      // up, which would outrun everything that runs on the wall clock (the websocket, the
      // servers' thread) and make a live device look stale.
      wall_start_ = wall - now_ / scale;
    }
  }
}

void SimPepper::Advance(double seconds) {
  const double end = now_ + seconds - 0.5 * options_.physics_dt_s;
  while (now_ < end) Step();
}

void SimPepper::AddStepListener(std::function<void(double)> listener) {
  listeners_.push_back(std::move(listener));
}

bool SimPepper::StepUntil(const std::function<bool()>& done, double timeout_s) {
  stopped_early_ = false;
  const double end = now_ + timeout_s;
  while (!done()) {
    if (stopped_early_ || (interrupted_ && interrupted_()) || now_ >= end) {
      stopMove();
      return false;
    }
    if (wait_for_step_) {
      wait_for_step_();
    } else {
      Step();
    }
  }
  return !stopped_early_;
}

}  // namespace holonav::sim
