#include "support/shake_stream.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/rigid_transform.h"

namespace holonav::testing {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Vector3d;

namespace {

struct Sines {
  double amplitude[3], frequency[3], phase[3];
  double At(double t) const {
    double v = 0;
    for (int k = 0; k < 3; ++k)
      v += amplitude[k] * std::sin(2 * M_PI * frequency[k] * t + phase[k]);
    return v;
  }
};

Sines RandomSines(std::mt19937_64& rng, double max_amplitude) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Sines s{};
  for (int k = 0; k < 3; ++k) {
    s.amplitude[k] = max_amplitude / 3.0 * (0.5 + 0.5 * unit(rng));
    s.frequency[k] = 0.3 + 1.2 * unit(rng);
    s.phase[k] = 2 * M_PI * unit(rng);
  }
  return s;
}

Isometry3d MapTFoot(const ShakeStreamOptions& o, double t) {
  if (!o.drive) return geometry::FromPlanar(2.0, -1.0, 0.3);
  // An arc at 0.25 m/s turning 0.1 rad/s, from (2, -1) heading 0.3.
  const double yaw = 0.3 + 0.1 * t, r = 0.25 / 0.1;
  return geometry::FromPlanar(2.0 + r * (std::sin(yaw) - std::sin(0.3)),
                              -1.0 - r * (std::cos(yaw) - std::cos(0.3)), yaw);
}

}  // namespace

ShakeStream MakeShakeStream(const ShakeStreamOptions& o) {
  std::mt19937_64 rng(o.seed * 7919 + 17);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Sines yaw = RandomSines(rng, 0.9 * o.shake_scale);
  const Sines pitch = RandomSines(rng, 0.4 * o.shake_scale);
  ShakeStream out;
  out.head_T_device = geometry::MakeTransform(
      Vector3d(0.09 + 0.02 * gauss(rng), 0.01 * gauss(rng), 0.12 + 0.02 * gauss(rng)),
      Eigen::Quaterniond(AngleAxisd(0.1 * gauss(rng), Vector3d::UnitZ()) *
                         AngleAxisd(-0.3 + 0.05 * gauss(rng), Vector3d::UnitY()) *
                         AngleAxisd(0.05 * gauss(rng), Vector3d::UnitX())));
  auto foot_T_head = [&](double t) {
    Isometry3d a = geometry::Translation(0.0, 0.0, o.neck_height_m);
    a.rotate(AngleAxisd(yaw.At(t), Vector3d::UnitZ()) * AngleAxisd(pitch.At(t), Vector3d::UnitY()));
    return a;
  };
  auto noisy_rotation = [&](double sigma) {
    const Vector3d v(sigma * gauss(rng), sigma * gauss(rng), sigma * gauss(rng));
    return v.norm() > 0 ? AngleAxisd(v.norm(), v.normalized()) : AngleAxisd::Identity();
  };
  // Device samples: stamp on the device clock; arrival = instant + latency (never before an
  // earlier arrival: a socket keeps order).
  double last_arrival = -1e9;
  for (int i = 0; i * (1.0 / o.device_rate_hz) < o.seconds; ++i) {
    const double t = i / o.device_rate_hz;
    const Isometry3d map_T_foot = MapTFoot(o, t);
    Isometry3d world_T_device = map_T_foot * foot_T_head(t) * out.head_T_device;
    world_T_device.translation() +=
        o.device_position_noise_m * Vector3d(gauss(rng), gauss(rng), gauss(rng));
    world_T_device.linear() =
        world_T_device.linear() * noisy_rotation(o.device_rotation_noise_rad).toRotationMatrix();
    localization::DeviceSample d;
    d.stamp = t + o.clock_offset_s;
    d.received = std::max(last_arrival + 1e-4,
                          t + std::max(0.002, o.latency_s + o.latency_jitter_s * gauss(rng)));
    last_arrival = d.received;
    d.world_T_device = world_T_device;
    out.device.push_back(d);
    out.true_map_T_foot.push_back(map_T_foot);
    out.true_robot_time.push_back(t);
  }
  for (int i = 0; i * (1.0 / o.encoder_rate_hz) < o.seconds; ++i) {
    const double t = i / o.encoder_rate_hz;
    const double seen = t - o.encoder_lag_s;  // the angles the encoders report now
    Isometry3d head = geometry::Translation(0.0, 0.0, o.neck_height_m);
    head.rotate(AngleAxisd(yaw.At(seen) + o.encoder_noise_rad * gauss(rng), Vector3d::UnitZ()) *
                AngleAxisd(pitch.At(seen) + o.encoder_noise_rad * gauss(rng), Vector3d::UnitY()));
    localization::RobotSample r;
    r.stamp = t;
    r.head_T_foot = head.inverse(Eigen::Isometry);
    r.odom_T_foot = MapTFoot(o, 0.0).inverse(Eigen::Isometry) * MapTFoot(o, t);  // exact odometry
    out.robot.push_back(r);
  }
  return out;
}

ShakeScore LocalizeShake(const ShakeStream& stream, const localization::LocalizerOptions& options) {
  localization::Localizer localizer(stream.head_T_device, options);
  ShakeScore score;
  std::size_t d = 0, r = 0;
  auto take = [&] {
    for (const auto& pose : localizer.TakeReady()) {
      // The device sample this pose came from (stamps are unique and increasing).
      const auto it = std::lower_bound(
          stream.device.begin(), stream.device.end(), pose.device_stamp,
          [](const localization::DeviceSample& s, double stamp) { return s.stamp < stamp; });
      const std::size_t i = static_cast<std::size_t>(it - stream.device.begin());
      const Isometry3d& truth = stream.true_map_T_foot[i];
      score.robot_time.push_back(stream.true_robot_time[i]);
      score.position_m.push_back(
          (pose.map_T_foot.translation() - truth.translation()).head<2>().norm());
      score.heading_rad.push_back(
          std::abs(geometry::WrapAngle(pose.yaw - *geometry::YawOnFloor(truth))));
      score.state.push_back(pose.state);
    }
  };
  // In arrival order on the robot clock: device samples when received, robot samples when read.
  while (d < stream.device.size() || r < stream.robot.size()) {
    const bool device_next =
        r >= stream.robot.size() ||
        (d < stream.device.size() && stream.device[d].received <= stream.robot[r].stamp);
    if (device_next) {
      localizer.AddDeviceSample(stream.device[d++]);
    } else {
      localizer.AddRobotSample(stream.robot[r++]);
    }
    if (!score.first_window_lag_s && localizer.LagMeasurements() > 0) {
      score.first_window_lag_s = localizer.EncoderLag();
      score.first_window_sigma_s =
          localizer.EncoderLagSigma(stream.device[d > 0 ? d - 1 : 0].received);
    }
    take();
  }
  score.lag_s = localizer.EncoderLag();
  score.lag_measurements = localizer.LagMeasurements();
  return score;
}

}  // namespace holonav::testing
