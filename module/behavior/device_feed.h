#pragma once
// What the robot has received from the HoloLens, and how the robot waits.
// DeviceFeed is filled by the bridge (or the simulated app) and read by behaviors;
// it is thread-safe and bounded (the oldest readings are dropped).

#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "calibration/calibration_log.h"

namespace holonav::behavior {

/// One device pose as received by the robot, on the robot's clock.
struct DeviceReading {
  double received_s = 0.0;
  double device_stamp = NAN;  ///< the device's own clock (s), for the clock mapping
  Eigen::Isometry3d world_T_device = Eigen::Isometry3d::Identity();
  bool tracking_ok = true;
  std::optional<calibration::FloorSample> floor;
};

/// The floor sample of a device pose from the floor plane the app sends (world frame,
/// a x + b y + c z + d = 0 with (a, b, c) the unit normal, up): the device's height above the
/// plane and the plane's normal in the device frame, through the pose as received (so the
/// pose's error turns the normal too, as on the robot).
calibration::FloorSample FloorSampleFromPlane(const Eigen::Vector4d& plane_in_world,
                                              const Eigen::Isometry3d& world_T_device);

class DeviceFeed {
 public:
  explicit DeviceFeed(std::size_t capacity = 4096) : capacity_(capacity) {}
  void Push(const DeviceReading& reading);
  /// Readings with t0 <= received_s <= t1, oldest first.
  std::vector<DeviceReading> Between(double t0, double t1) const;
  std::optional<DeviceReading> Latest() const;

 private:
  mutable std::mutex mutex_;
  std::size_t capacity_;
  std::deque<DeviceReading> readings_;
};

/// The robot's clock as behaviors see it: real time on the robot, simulated time in tests.
class RobotClock {
 public:
  virtual ~RobotClock() = default;
  virtual double Now() = 0;
  virtual void Sleep(double seconds) = 0;
};

}  // namespace holonav::behavior
