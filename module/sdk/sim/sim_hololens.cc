#include "sdk/sim/sim_hololens.h"

#include <algorithm>
#include <cmath>

#include "geometry/rigid_transform.h"

namespace holonav::sim {

using Eigen::Isometry3d;
using Eigen::Vector3d;

Isometry3d PaperHeadTDevice() {
  const Vector3d axis = Vector3d(0.511814, -0.49433, -0.70262).normalized();
  return geometry::MakeTransform(Vector3d(0.083285, 0.031271, 0.129084),
                                 Eigen::Quaterniond(Eigen::AngleAxisd(1.66594, axis)));
}

Status SimHoloLensOptions::Validate() const {
  auto bad = [](const std::string& name, const std::string& rule) {
    return Status::Failure("simulated HoloLens option " + name + " must be " + rule);
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(rate_hz, 1.0, 1000.0)) return bad("rate_hz", "in [1, 1000]");
  if (!in(latency_s, 0.0, 2.0)) return bad("latency_s", "in [0, 2] s");
  if (!in(latency_jitter_s, 0.0, 1.0)) return bad("latency_jitter_s", "in [0, 1] s");
  if (!std::isfinite(clock_offset_s)) return bad("clock_offset_s", "finite");
  if (!in(position_noise_m, 0.0, 1.0)) return bad("position_noise_m", "in [0, 1] m");
  if (!in(rotation_noise_rad, 0.0, 1.0)) return bad("rotation_noise_rad", "in [0, 1] rad");
  if (!in(drift_fraction, 0.0, 1.0)) return bad("drift_fraction", "in [0, 1]");
  if (!in(yaw_drift_rad_per_m, 0.0, 1.0)) return bad("yaw_drift_rad_per_m", "in [0, 1]");
  if (!in(drift_travel_slack_m, 0.0, 100.0)) return bad("drift_travel_slack_m", "in [0, 100] m");
  if (!in(drift_direction_correlation_m, 0.01, 1e6)) {
    return bad("drift_direction_correlation_m", "> 0");
  }
  if (!in(floor_plane_normal_noise_rad, 0.0, 1.0))
    return bad("floor_plane_normal_noise_rad", "in [0, 1]");
  if (!in(floor_plane_height_noise_m, 0.0, 1.0))
    return bad("floor_plane_height_noise_m", "in [0, 1] m");
  if (!in(floor_plane_period_s, 0.01, 3600.0))
    return bad("floor_plane_period_s", "in [0.01, 3600] s");
  if (!head_T_device.matrix().allFinite()) return bad("head_T_device", "finite");
  if (!map_T_world_planar.allFinite()) return bad("map_T_world", "finite");
  if (!std::isfinite(world_origin_height_m)) return bad("world_origin_height_m", "finite");
  for (const TrackingLoss& loss : losses) {
    if (!(loss.end_s > loss.start_s)) return bad("losses", "intervals with end > start");
  }
  return Status::Ok();
}

Isometry3d SimHoloLensOptions::MapTWorld() const {
  Isometry3d map_T_world =
      geometry::FromPlanar(map_T_world_planar.x(), map_T_world_planar.y(), map_T_world_planar.z());
  map_T_world.translation().z() = world_origin_height_m;
  return map_T_world;
}

SimHoloLens::SimHoloLens(const SimHoloLensOptions& options, SimPepper& robot)
    : options_(options),
      robot_(robot),
      rng_(options.seed),
      world_T_map_(options.MapTWorld().inverse(Eigen::Isometry)) {
  std::sort(options_.jumps.begin(), options_.jumps.end(),
            [](const auto& a, const auto& b) { return a.at_s < b.at_s; });
  drift_direction_rad_ = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng_);
  next_sample_s_ = robot_.Now();
  robot_.AddStepListener([this](double now) { OnStep(now); });
}

Vector3d SimHoloLens::DriftPosition() const {
  const Vector3d p = TrueWorldTDevice().translation();
  return drift_ * p - p;
}

double SimHoloLens::DriftYaw() const {
  return std::atan2(drift_.linear()(1, 0), drift_.linear()(0, 0));
}

Isometry3d SimHoloLens::TrueWorldTDevice() const {
  return world_T_map_ * robot_.TrueMapTFoot() * robot_.TrueFootTHead() * options_.head_T_device;
}

void SimHoloLens::OnStep(double now) {
  // Drift accumulates with travel: the reference point is dragged along on a leash.
  const Vector3d position = TrueWorldTDevice().translation();
  if (!travel_initialised_) {
    travel_reference_ = position;
    travel_initialised_ = true;
  }
  const Vector3d offset = position - travel_reference_;
  const double beyond = offset.norm() - options_.drift_travel_slack_m;
  double travel = 0.0;
  if (beyond > 0.0) {
    travel = beyond;
    travel_reference_ += offset.normalized() * beyond;
  }
  if (travel > 0.0) {
    drift_direction_rad_ +=
        std::sqrt(2.0 * travel / options_.drift_direction_correlation_m) * unit_normal_(rng_);
    const Vector3d step =
        options_.drift_fraction * travel *
        Vector3d(std::cos(drift_direction_rad_), std::sin(drift_direction_rad_), 0);
    const double turn = options_.yaw_drift_rad_per_m * std::sqrt(travel) * unit_normal_(rng_);
    // Turn about the device's measured position, then shift: E <- T(step) R_about(p, turn) E.
    const Vector3d p = drift_ * position;
    drift_ = geometry::Translation(step.x(), step.y(), step.z()) *
             geometry::Translation(p.x(), p.y(), p.z()) * geometry::RotationZ(turn) *
             geometry::Translation(-p.x(), -p.y(), -p.z()) * drift_;
  }
  while (next_jump_ < options_.jumps.size() && options_.jumps[next_jump_].at_s <= now) {
    const RelocalisationJump& jump = options_.jumps[next_jump_++];
    const Vector3d p = drift_ * position;
    drift_ = geometry::Translation(jump.dx_m, jump.dy_m, 0.0) *
             geometry::Translation(p.x(), p.y(), p.z()) * geometry::RotationZ(jump.dyaw_rad) *
             geometry::Translation(-p.x(), -p.y(), -p.z()) * drift_;
  }

  if (now + 1e-9 >= next_sample_s_) {
    in_flight_.push_back(Measure(now));
    next_sample_s_ += 1.0 / options_.rate_hz;
    if (next_sample_s_ < now) next_sample_s_ = now + 1.0 / options_.rate_hz;
  }
  while (!in_flight_.empty() && in_flight_.front().sample.received <= now + 1e-9) {
    const DeviceMeasurement measurement = in_flight_.front();
    in_flight_.pop_front();
    if (listener_) listener_(measurement);
  }
}

DeviceMeasurement SimHoloLens::Measure(double now) {
  DeviceMeasurement m;
  m.true_time_s = now;
  m.true_world_T_device = TrueWorldTDevice();
  m.true_map_T_foot = robot_.TrueMapTFoot();

  bool lost = false;
  for (const TrackingLoss& loss : options_.losses) {
    if (now >= loss.start_s && now < loss.end_s) lost = true;
  }
  Vector3d jitter_position, jitter_rotation;
  for (int i = 0; i < 3; ++i) jitter_position[i] = options_.position_noise_m * unit_normal_(rng_);
  for (int i = 0; i < 3; ++i) jitter_rotation[i] = options_.rotation_noise_rad * unit_normal_(rng_);
  Isometry3d measured = drift_ * m.true_world_T_device;
  measured.translation() += jitter_position;
  measured.linear() =
      (measured.rotation() * geometry::FromRotationVector(jitter_rotation).toRotationMatrix());
  if (lost) {
    measured = last_tracked_world_T_device_.value_or(measured);
  } else {
    last_tracked_world_T_device_ = measured;
  }
  m.sample.world_T_device = measured;
  m.sample.tracking_ok = !lost;
  m.sample.stamp = now + options_.clock_offset_s;
  const double latency =
      std::max(0.001, options_.latency_s + options_.latency_jitter_s * unit_normal_(rng_));
  m.sample.received = std::max(last_received_s_, now + latency);
  last_received_s_ = m.sample.received;

  // The floor plane the app sends, world frame: z = -world_origin_height (n = up, d = height),
  // with its estimate's error (redrawn every floor_plane_period_s).
  // The plane is fitted to the floor around the device: it tilts about the floor point below
  // the device at the refit (p0), not about the world origin.
  const bool plane_noise =
      options_.floor_plane_normal_noise_rad > 0.0 || options_.floor_plane_height_noise_m > 0.0;
  if (plane_noise && now >= next_floor_plane_s_) {  // no draws without: the seeds' streams stay
    next_floor_plane_s_ = now + options_.floor_plane_period_s;
    floor_plane_tilt_ = Vector3d(options_.floor_plane_normal_noise_rad * unit_normal_(rng_),
                                 options_.floor_plane_normal_noise_rad * unit_normal_(rng_), 0.0);
    floor_plane_dz_m_ = options_.floor_plane_height_noise_m * unit_normal_(rng_);
    floor_plane_pivot_ = m.true_world_T_device.translation();
    floor_plane_pivot_.z() = -options_.world_origin_height_m;
  }
  if (!plane_noise) {
    m.floor_plane_world = Eigen::Vector4d(0.0, 0.0, 1.0, options_.world_origin_height_m);
    return m;
  }
  const Vector3d plane_normal = geometry::FromRotationVector(floor_plane_tilt_) * Vector3d::UnitZ();
  // n·p + d = 0 at p0 lifted by dz.
  m.floor_plane_world << plane_normal,
      -plane_normal.dot(floor_plane_pivot_ + floor_plane_dz_m_ * Vector3d::UnitZ());
  return m;
}

}  // namespace holonav::sim
