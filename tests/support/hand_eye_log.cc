#include "support/hand_eye_log.h"

#include <cmath>
#include <random>

#include "geometry/rigid_transform.h"

namespace holonav::testing {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Vector3d;

const char* StationLayoutName(StationLayout layout) {
  return layout == StationLayout::kMinimal ? "5-station minimum" : "behavior's 6 stations";
}

namespace {

struct Joints {
  double knee = 0, hip_pitch = 0, hip_roll = 0, yaw = 0, pitch = 0;
};

Isometry3d FootTHead(const Joints& j) {
  Isometry3d a = geometry::Translation(0.0, 0.0, 0.33);
  a.rotate(AngleAxisd(j.knee, Vector3d::UnitY()));
  a.translate(Vector3d(0.0, 0.0, 0.27));
  a.rotate(AngleAxisd(j.hip_pitch, Vector3d::UnitY()) * AngleAxisd(j.hip_roll, Vector3d::UnitX()));
  a.translate(Vector3d(0.0, 0.0, 0.45));
  a.rotate(AngleAxisd(j.yaw, Vector3d::UnitZ()) * AngleAxisd(j.pitch, Vector3d::UnitY()));
  a.translate(Vector3d(0.0, 0.0, 0.09));
  return a;
}

Eigen::Matrix3d SmallRotation(const Vector3d& v) {
  return v.norm() > 0 ? AngleAxisd(v.norm(), v.normalized()).toRotationMatrix()
                      : Eigen::Matrix3d::Identity();
}

}  // namespace

HandEyeLog MakeHandEyeLog(const HandEyeLogOptions& o) {
  std::mt19937_64 rng(o.seed * 104729 + 3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto gauss3 = [&](double sigma) {
    return Vector3d(sigma * gauss(rng), sigma * gauss(rng), sigma * gauss(rng));
  };
  HandEyeLog out;
  // A mount like a visor on a head: ~10 cm forward, ~12 cm up, pitched down, a few degrees off.
  out.head_T_device = geometry::MakeTransform(
      Vector3d(0.10, 0.0, 0.12) + gauss3(0.02),
      Eigen::Quaterniond(SmallRotation(Vector3d(0.0, -0.25, 0.0) + gauss3(0.1))));
  const Isometry3d odom_T_foot =
      geometry::FromPlanar(3.0 * gauss(rng), 3.0 * gauss(rng), M_PI * (2 * unit(rng) - 1));
  // The HoloLens world: gravity along -y (y up), an arbitrary heading and origin.
  Isometry3d world_T_odom = geometry::MakeTransform(
      gauss3(2.0), Eigen::Quaterniond(AngleAxisd(-M_PI / 2, Vector3d::UnitX()) *
                                      AngleAxisd(M_PI * (2 * unit(rng) - 1), Vector3d::UnitZ())));
  std::vector<std::pair<double, double>> head;
  const double a = o.head_yaw_rad, p = o.head_pitch_rad;
  if (o.layout == StationLayout::kMinimal) {
    head = {{0, 0}, {a, 0}, {-a, 0}, {0, p}, {a / 2, p / 2}};
  } else {
    head = {{0, 0}, {a, 0}, {-a, 0}, {0, 0}, {0, p}, {0, 0}};
  }
  const Joints sag{0.01 * gauss(rng), 0.01 * gauss(rng), 0.005 * gauss(rng), 0, 0};
  Vector3d floor_normal_error = Vector3d::Zero();
  double floor_height_error = 0.0;
  for (std::size_t i = 0; i < head.size(); ++i) {
    Joints truth = sag;
    truth.yaw = head[i].first + 0.003 * gauss(rng);
    truth.pitch = head[i].second + 0.003 * gauss(rng);
    Joints read = truth;
    for (double* j : {&read.knee, &read.hip_pitch, &read.hip_roll, &read.yaw, &read.pitch}) {
      *j += o.encoder_noise_rad * gauss(rng);
    }
    calibration::Station s;
    s.stamp = 10.0 * i;
    s.head_T_foot = FootTHead(read).inverse(Eigen::Isometry);
    s.odom_T_head = odom_T_foot * FootTHead(read);
    const Isometry3d true_odom_T_device = odom_T_foot * FootTHead(truth) * out.head_T_device;
    const Isometry3d world_T_device = world_T_odom * true_odom_T_device;
    s.world_T_device = world_T_device;
    s.world_T_device.linear() = world_T_device.linear() * SmallRotation(gauss3(o.device_noise_rad));
    s.world_T_device.translation() += gauss3(o.device_noise_m);
    if (o.floor) {
      if (i == 0 || unit(rng) > o.floor_keep_probability) {
        floor_normal_error = gauss3(o.floor_normal_noise_rad);
        floor_height_error = o.floor_height_noise_m * gauss(rng);
      }
      // The floor's normal (odom z) tilted by the plane's error in the room, brought into the
      // device frame the way an app does it: through the device's own (noisy) pose.
      const Vector3d up_in_world =
          world_T_odom.rotation() * SmallRotation(floor_normal_error) * Vector3d::UnitZ();
      calibration::FloorSample f;
      f.normal_in_device = (s.world_T_device.rotation().transpose() * up_in_world).normalized();
      f.height_m =
          true_odom_T_device.translation().z() - odom_T_foot.translation().z() + floor_height_error;
      s.floor = f;
    }
    out.log.stations.push_back(s);
  }
  for (std::size_t i = 0; i + 1 < head.size(); ++i) {
    out.log.transitions.push_back({i, i + 1, calibration::TransitionKind::kRotation});
  }
  return out;
}

}  // namespace holonav::testing
