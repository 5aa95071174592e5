#pragma once
// Pepper's base sensors as ALMemory holds them (the SDK boundary: what the robot writes, what
// the service reads, what the simulated Pepper produces; numbers and sources in
// docs/simulation.md):
//   - three horizontal lasers (Front, Left, Right), 15 segments each, at
//     Device/SubDeviceList/Platform/LaserSensor/<Side>/Horizontal/SegNN/{X,Y}/Sensor/Value:
//     the point each segment sees, metres, in that laser's own frame (x along the laser's axis);
//     Seg01 is the leftmost segment, Seg15 the rightmost (as naoqi_driver reads them);
//   - two sonars, Device/SubDeviceList/Platform/{Front,Back}/Sonar/Sensor/Value: the nearest
//     echo's distance, metres.
// Frames: each sensor's pose in the robot's foot frame (base_footprint: on the floor under the
// base, x forward, y left) from Pepper's URDF / naoqi_driver (front laser 0.056 m ahead, side
// lasers 0.018 m behind and 0.090 m out, turned +-1.757 rad; sonars 0.070 m ahead / 0.072 m
// behind, the back one turned pi).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/result.h"
#include "sdk/memory.h"

namespace holonav::sdk {

inline constexpr int kLaserSegments = 15;

/// One sensor's mounting in the foot frame (planar: x, y, yaw) and height above the floor.
struct SensorMount {
  const char* name;
  double x_m, y_m, yaw_rad;
  double height_m;  ///< what it sees is at this height
};

struct BaseSensorSpec {
  /// Front, Left, Right (in the key order of LaserKeys()).
  SensorMount lasers[3] = {{"Front", 0.0562, 0.0, 0.0, 0.04},
                           {"Left", -0.018, 0.0899, 1.757, 0.04},
                           {"Right", -0.018, -0.0899, -1.757, 0.04}};
  double segment_width_rad = 4.0 * M_PI / 180.0;  ///< 15 segments over a 60 deg field
  double laser_min_range_m = 0.1;                 ///< naoqi_driver's range_min default
  double laser_max_range_m = 3.0;  ///< naoqi_driver's range_max default; farther: no return
  /// Front, Back (in the key order of SonarKeys()).
  SensorMount sonars[2] = {{"Front", 0.0699, 0.0, 0.0, 0.23}, {"Back", -0.0718, 0.0, M_PI, 0.28}};
  double sonar_cone_rad = 60.0 * M_PI / 180.0;  ///< Aldebaran: effective cone 60 deg
  double sonar_min_range_m = 0.15;              ///< Aldebaran: operational 0.15 - 2.5 m
  double sonar_max_range_m = 2.5;
};

/// The centre direction of laser segment k (0-based, 0 = Seg01) in the laser's frame, radians.
double SegmentAngle(const BaseSensorSpec& spec, int k);

/// The 90 laser keys: Front, Left, Right; Seg01 .. Seg15; X then Y.
const std::vector<std::string>& LaserKeys();
/// The 2 sonar keys: Front, Back.
const std::vector<std::string>& SonarKeys();
/// LaserKeys() then SonarKeys(): what one getListData reads.
const std::vector<std::string>& BaseSensorKeys();

/// One ray in the foot frame: from the sensor at `origin` to `end`; hit: something is there,
/// otherwise nothing was seen up to `end`.
struct SensorRay {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  bool hit = false;
  bool sonar = false;
  /// A laser ray's segment, 0 (Seg01, the field's left edge) to kLaserSegments - 1 (its right
  /// edge); -1 for a sonar.
  int segment = -1;
};

/// A frame of the base sensors decoded into rays. Lasers: one ray per segment (a point beyond
/// laser_max_range_m or not finite: a ray of that length without a hit; closer than
/// laser_min_range_m: not a reading, left out). Sonars: one ray along the axis (within the
/// operational range: a hit at that distance; beyond: no hit to sonar_max_range_m).
struct BaseScan {
  std::vector<SensorRay> rays;
  int laser_returns = 0;  ///< laser segments that saw something
};

/// `values`: the 92 numbers of BaseSensorKeys(), in order. Error: the wrong count.
Result<BaseScan> DecodeBaseScan(const std::vector<double>& values, const BaseSensorSpec& spec);

/// Reads the 92 values in one getListData. Error: the robot does not answer, or a value is not
/// a number (the reason says which).
Result<std::vector<double>> ReadBaseSensorValues(Memory& memory);

}  // namespace holonav::sdk
