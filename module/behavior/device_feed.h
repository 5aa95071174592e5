#pragma once
// What the robot has received from the HoloLens, and how the robot waits.
// DeviceFeed is filled by the bridge (or the simulated app) and read by behaviors;
// it is thread-safe and bounded (the oldest readings are dropped).

#include <Eigen/Geometry>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "calibration/calibration_log.h"

namespace holonav::behavior {

/// One device pose as received by the robot, on the robot's clock.
struct DeviceReading {
  double received_s = 0.0;
  Eigen::Isometry3d world_T_device = Eigen::Isometry3d::Identity();
  bool tracking_ok = true;
  std::optional<calibration::FloorSample> floor;
};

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
