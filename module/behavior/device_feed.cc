#include "behavior/device_feed.h"

namespace holonav::behavior {

calibration::FloorSample FloorSampleFromPlane(const Eigen::Vector4d& plane_in_world,
                                              const Eigen::Isometry3d& world_T_device) {
  const Eigen::Vector3d n_world = plane_in_world.head<3>();
  return calibration::FloorSample{n_world.dot(world_T_device.translation()) + plane_in_world[3],
                                  world_T_device.rotation().transpose() * n_world};
}

void DeviceFeed::Push(const DeviceReading& reading) {
  std::lock_guard<std::mutex> lock(mutex_);
  readings_.push_back(reading);
  while (readings_.size() > capacity_) readings_.pop_front();
}

std::vector<DeviceReading> DeviceFeed::Between(double t0, double t1) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<DeviceReading> out;
  for (const DeviceReading& r : readings_) {
    if (r.received_s >= t0 && r.received_s <= t1) out.push_back(r);
  }
  return out;
}

std::optional<DeviceReading> DeviceFeed::Latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (readings_.empty()) return std::nullopt;
  return readings_.back();
}

}  // namespace holonav::behavior
