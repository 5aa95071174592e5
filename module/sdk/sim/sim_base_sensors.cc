#include "sdk/sim/sim_base_sensors.h"

#include <cmath>
#include <limits>

#include "geometry/rigid_transform.h"

namespace holonav::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

Status SimBaseSensorsOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!(positive(laser_rate_hz) && laser_rate_hz <= 100.0))
    return Status::Failure("sensors laser_rate_hz must be in (0, 100]");
  if (!(positive(sonar_rate_hz) && sonar_rate_hz <= 100.0))
    return Status::Failure("sensors sonar_rate_hz must be in (0, 100]");
  if (!(std::isfinite(laser_noise_m) && laser_noise_m >= 0.0 && laser_noise_m <= 0.5))
    return Status::Failure("sensors laser_noise_m must be in [0, 0.5] m");
  if (!(std::isfinite(sonar_noise_m) && sonar_noise_m >= 0.0 && sonar_noise_m <= 0.5))
    return Status::Failure("sensors sonar_noise_m must be in [0, 0.5] m");
  if (rays_per_segment < 1 || rays_per_segment > 16)
    return Status::Failure("sensors rays_per_segment must be in [1, 16]");
  if (!positive(sonar_no_echo_m)) return Status::Failure("sensors sonar_no_echo_m must be > 0");
  for (const auto& [t0, t1] : stalls) {
    if (!(std::isfinite(t0) && std::isfinite(t1) && t0 <= t1))
      return Status::Failure("sensors stalls: each [t0, t1] finite with t0 <= t1");
  }
  return Status::Ok();
}

SimBaseSensors::SimBaseSensors(const SimBaseSensorsOptions& options,
                               const sdk::BaseSensorSpec& spec, const nav::OccupancyGrid& map,
                               const SiteObstacles* obstacles, SimPepper& pepper, SimMemory& memory)
    : options_(options),
      spec_(spec),
      map_(map),
      obstacles_(obstacles),
      pepper_(pepper),
      memory_(memory),
      rng_(options.seed) {
  WriteLasers(pepper_.Now());
  WriteSonars(pepper_.Now());
  next_laser_s_ = pepper_.Now() + 1.0 / options_.laser_rate_hz;
  next_sonar_s_ = pepper_.Now() + 1.0 / options_.sonar_rate_hz;
}

bool SimBaseSensors::Stalled(double now_s) const {
  if (stalled_) return true;
  for (const auto& [t0, t1] : options_.stalls)
    if (now_s >= t0 && now_s < t1) return true;
  return false;
}

void SimBaseSensors::OnStep(double now_s) {
  if (now_s + 1e-9 >= next_laser_s_) {
    next_laser_s_ += 1.0 / options_.laser_rate_hz;
    if (next_laser_s_ < now_s) next_laser_s_ = now_s + 1.0 / options_.laser_rate_hz;
    if (!Stalled(now_s)) WriteLasers(now_s);
  }
  if (now_s + 1e-9 >= next_sonar_s_) {
    next_sonar_s_ += 1.0 / options_.sonar_rate_hz;
    if (next_sonar_s_ < now_s) next_sonar_s_ = now_s + 1.0 / options_.sonar_rate_hz;
    if (!Stalled(now_s)) WriteSonars(now_s);
  }
}

double SimBaseSensors::TrueRange(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                                 double max_range_m, double t, double z_m) const {
  // The map's walls by marching at a quarter cell (within 1.3 cm at 0.05 m cells), then the
  // boxes and people exactly.
  double wall = kInf;
  const double step = 0.25 * map_.resolution;
  for (double r = 0.0; r <= max_range_m; r += step) {
    const Eigen::Vector2d p = origin + r * dir;
    const auto cell = map_.CellAt(p.x(), p.y());
    if (!cell || map_.At(*cell) != nav::kFree) {
      wall = r;
      break;
    }
  }
  const double other =
      obstacles_ ? obstacles_->RayCast(origin, dir, std::min(wall, max_range_m), t, z_m) : kInf;
  return std::min(wall, other);
}

void SimBaseSensors::WriteLasers(double now_s) {
  const Eigen::Vector3d map_T_foot = geometry::ToPlanar(pepper_.TrueMapTFoot());
  const Eigen::Vector2d foot = map_T_foot.head<2>();
  const double foot_yaw = map_T_foot.z();
  const double cast_range = spec_.laser_max_range_m + 0.5;
  std::vector<double> values;
  values.reserve(sdk::LaserKeys().size());
  for (const sdk::SensorMount& m : spec_.lasers) {
    const double c = std::cos(foot_yaw), s = std::sin(foot_yaw);
    const Eigen::Vector2d origin =
        foot + Eigen::Vector2d(c * m.x_m - s * m.y_m, s * m.x_m + c * m.y_m);
    for (int k = 0; k < sdk::kLaserSegments; ++k) {
      const double centre = sdk::SegmentAngle(spec_, k);
      double best = kInf, best_angle = centre;
      for (int r = 0; r < options_.rays_per_segment; ++r) {
        const double offset =
            options_.rays_per_segment == 1
                ? 0.0
                : spec_.segment_width_rad * ((r + 0.5) / options_.rays_per_segment - 0.5);
        const double a = centre + offset;
        const double world_angle = foot_yaw + m.yaw_rad + a;
        const double range =
            TrueRange(origin, Eigen::Vector2d(std::cos(world_angle), std::sin(world_angle)),
                      cast_range, now_s, m.height_m);
        if (range < best) {
          best = range;
          best_angle = a;
        }
      }
      double range = best;
      if (std::isfinite(range))
        range = std::max(0.0, range + options_.laser_noise_m * normal_(rng_));
      if (!std::isfinite(range) || range > cast_range) {
        range = 2.0 * cast_range;  // no return: a point beyond the range, as the robot reports
        best_angle = centre;
      }
      values.push_back(range * std::cos(best_angle));  // X, in the laser's frame
      values.push_back(range * std::sin(best_angle));  // Y
    }
  }
  memory_.InsertDataList(sdk::LaserKeys(), values);
  ++laser_frames_;
}

void SimBaseSensors::WriteSonars(double now_s) {
  const Eigen::Vector3d map_T_foot = geometry::ToPlanar(pepper_.TrueMapTFoot());
  const Eigen::Vector2d foot = map_T_foot.head<2>();
  const double foot_yaw = map_T_foot.z();
  std::vector<double> values;
  for (const sdk::SensorMount& m : spec_.sonars) {
    const double c = std::cos(foot_yaw), s = std::sin(foot_yaw);
    const Eigen::Vector2d origin =
        foot + Eigen::Vector2d(c * m.x_m - s * m.y_m, s * m.x_m + c * m.y_m);
    double best = kInf;
    const int rays = 13;  // across the cone: the nearest echo in it
    for (int r = 0; r < rays; ++r) {
      const double a = foot_yaw + m.yaw_rad + spec_.sonar_cone_rad * (r / (rays - 1.0) - 0.5);
      best = std::min(best, TrueRange(origin, Eigen::Vector2d(std::cos(a), std::sin(a)),
                                      options_.sonar_no_echo_m, now_s, m.height_m));
    }
    double value = options_.sonar_no_echo_m;
    if (std::isfinite(best)) {
      const double noisy = std::max(0.0, best + options_.sonar_noise_m * normal_(rng_));
      value = std::min(options_.sonar_no_echo_m, 0.03 * std::round(noisy / 0.03));
    }
    values.push_back(value);
  }
  memory_.InsertDataList(sdk::SonarKeys(), values);
}

}  // namespace holonav::sim
