#pragma once
// The simulated companion app on a simulated site: what the simulated HoloLens measures goes to
// the bridge as the real app sends it (the tracking state when it changes, the floor plane
// every floor_period_s, every pose, the spatial mesh), over a real websocket client
// (bridge::CompanionApp). Used by `holonav --sim` (tools/sim_system.h) and by the fake NAOqi
// (tools/holonav_fake_naoqi.cc). Thread-safe: the world's thread publishes, others connect.

#include <functional>
#include <memory>
#include <mutex>

#include "companion-sim/companion_app.h"
#include "sdk/sim/sim_site.h"

namespace holonav::tools {

class SimCompanion {
 public:
  explicit SimCompanion(double floor_period_s = 1.0) : floor_period_s_(floor_period_s) {}

  /// Connects (replacing any connection): with options.token, or by exchanging
  /// options.pairing_code. Then the tracking state and the floor go out with the next pose.
  Status Connect(const bridge::CompanionOptions& options);
  void Disconnect();
  bool Connected() const;
  /// Called with every measurement before it is sent (the demo's ground truth).
  void SetTap(std::function<void(const sim::DeviceMeasurement&)> tap) { tap_ = std::move(tap); }
  /// A sink for sim::SimSite::SetDeviceSink: poses and meshes into this app.
  sim::DeviceSink Sink();
  /// Sends one measurement; a failed send drops the connection (the robot went away).
  void Publish(const sim::DeviceMeasurement& m);
  void PublishMesh(const geometry::TriangleMesh& mesh_in_world);

 private:
  const double floor_period_s_;
  mutable std::mutex mutex_;  // guards everything below
  std::unique_ptr<bridge::CompanionApp> app_;
  double next_floor_s_ = 0.0;
  bool last_tracking_ok_ = false;
  bool tracking_sent_ = false;
  std::function<void(const sim::DeviceMeasurement&)> tap_;
};

}  // namespace holonav::tools
