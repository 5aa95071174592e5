#include "sdk/base_sensors.h"

#include <cmath>
#include <cstdio>

namespace holonav::sdk {

double SegmentAngle(const BaseSensorSpec& spec, int k) {
  // Seg01 leftmost (+28 deg), Seg15 rightmost (-28 deg): 15 x 4 deg about the laser's axis.
  return (0.5 * (kLaserSegments - 1) - k) * spec.segment_width_rad;
}

const std::vector<std::string>& LaserKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const char* side : {"Front", "Left", "Right"}) {
      for (int s = 1; s <= kLaserSegments; ++s) {
        char seg[8];
        std::snprintf(seg, sizeof seg, "Seg%02d", s);
        for (const char* axis : {"X", "Y"}) {
          k.push_back(std::string("Device/SubDeviceList/Platform/LaserSensor/") + side +
                      "/Horizontal/" + seg + "/" + axis + "/Sensor/Value");
        }
      }
    }
    return k;
  }();
  return keys;
}

const std::vector<std::string>& SonarKeys() {
  static const std::vector<std::string> keys = {
      "Device/SubDeviceList/Platform/Front/Sonar/Sensor/Value",
      "Device/SubDeviceList/Platform/Back/Sonar/Sensor/Value"};
  return keys;
}

const std::vector<std::string>& BaseSensorKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = LaserKeys();
    k.insert(k.end(), SonarKeys().begin(), SonarKeys().end());
    return k;
  }();
  return keys;
}

namespace {
Eigen::Vector2d InFoot(const SensorMount& m, const Eigen::Vector2d& p_in_sensor) {
  const double c = std::cos(m.yaw_rad), s = std::sin(m.yaw_rad);
  return Eigen::Vector2d(m.x_m + c * p_in_sensor.x() - s * p_in_sensor.y(),
                         m.y_m + s * p_in_sensor.x() + c * p_in_sensor.y());
}
}  // namespace

Result<BaseScan> DecodeBaseScan(const std::vector<double>& values, const BaseSensorSpec& spec) {
  if (values.size() != BaseSensorKeys().size()) {
    return Error{"base sensors: expected " + std::to_string(BaseSensorKeys().size()) +
                 " values, got " + std::to_string(values.size())};
  }
  BaseScan scan;
  for (int l = 0; l < 3; ++l) {
    const SensorMount& m = spec.lasers[l];
    for (int k = 0; k < kLaserSegments; ++k) {
      const std::size_t at = static_cast<std::size_t>(2 * (l * kLaserSegments + k));
      const Eigen::Vector2d p(values[at], values[at + 1]);
      SensorRay ray;
      ray.origin = InFoot(m, Eigen::Vector2d::Zero());
      ray.segment = k;
      const double range = p.norm();
      if (std::isfinite(range) && range < spec.laser_min_range_m) continue;  // not a reading
      if (!std::isfinite(range) || range > spec.laser_max_range_m) {
        const double a = SegmentAngle(spec, k);
        ray.end = InFoot(m, spec.laser_max_range_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
      } else {
        ray.end = InFoot(m, p);
        ray.hit = true;
        ++scan.laser_returns;
      }
      scan.rays.push_back(ray);
    }
  }
  for (int s = 0; s < 2; ++s) {
    const SensorMount& m = spec.sonars[s];
    const double range = values[LaserKeys().size() + static_cast<std::size_t>(s)];
    if (!std::isfinite(range) || range < spec.sonar_min_range_m) continue;
    SensorRay ray;
    ray.sonar = true;
    ray.origin = InFoot(m, Eigen::Vector2d::Zero());
    ray.hit = range <= spec.sonar_max_range_m;
    ray.end = InFoot(m, Eigen::Vector2d(ray.hit ? range : spec.sonar_max_range_m, 0.0));
    scan.rays.push_back(ray);
  }
  return scan;
}

Result<std::vector<double>> ReadBaseSensorValues(Memory& memory) {
  MemoryValue list;
  try {
    list = memory.getListData(BaseSensorKeys());
  } catch (const std::exception& e) {
    return Error{std::string("base sensors: ") + e.what()};
  }
  if (!list.is_array() || list.size() != BaseSensorKeys().size()) {
    return Error{"base sensors: ALMemory.getListData did not return " +
                 std::to_string(BaseSensorKeys().size()) + " values"};
  }
  std::vector<double> values;
  values.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_number()) {
      return Error{"base sensors: " + BaseSensorKeys()[i] + " is not a number"};
    }
    values.push_back(list[i].get<double>());
  }
  return values;
}

}  // namespace holonav::sdk
