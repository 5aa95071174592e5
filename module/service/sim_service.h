#pragma once
// The HoloNav service on the simulated Pepper (the mocked SDK): what tests, `holonav --sim` and
// `./run demo` run. It builds one SimWorld on the floor map, with the HoloLens on Pepper's
// head, and the spatial mesh of the map's walls as the HoloLens sees it (through its drift:
// docs/simulation.md), resent every mesh_period_s as a real device's spatial map updates.
// The device's data reach the service either in process (tests) or through a sink the caller
// sets (the simulated companion app over the websocket, in `holonav --sim`).
// Not thread-safe beyond the service's own guarantees: one thread steps the world.

#include <atomic>
#include <functional>
#include <memory>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "sdk/sim/sim_world.h"
#include "service/holonav_service.h"

namespace holonav::service {

struct SimServiceOptions {
  std::uint64_t seed = 1;
  bool real_time = false;   ///< pace to the wall clock
  double time_scale = 0.0;  ///< without real_time: this many times the wall clock (0: no pacing)
  Eigen::Vector3d initial_map_pose = Eigen::Vector3d(40.0, 45.0, -2.0);  ///< willow's corridor
  Eigen::Vector3d map_T_world_planar = Eigen::Vector3d(1.0, 2.0, 0.3);   ///< the device's world
  double mesh_period_s = 5.0;  ///< the mesh (as seen through the drift) is resent this often
  /// The first mesh is the whole map's; each resend holds the surfaces within this distance
  /// of the device (a HoloLens updates what it sees): 0.4 MB instead of willow's 7.5 MB.
  double mesh_update_radius_m = 8.0;
};

/// What the simulated HoloLens sends, as the companion app would.
struct DeviceSink {
  std::function<void(const sim::DeviceMeasurement&)> pose;  ///< every measurement (60 Hz)
  std::function<void(const geometry::TriangleMesh&)> mesh;  ///< every mesh_period_s
};

class SimService {
 public:
  /// `service_options.map_yaml` is the world's map too.
  static Result<std::unique_ptr<SimService>> Create(const ServiceOptions& service_options,
                                                    const SimServiceOptions& options);
  /// Replaces the in-process delivery (call before stepping). An empty sink: the device is gone.
  void SetDeviceSink(DeviceSink sink);
  /// The in-process delivery (the default): poses, floor, tracking and mesh into the service.
  DeviceSink InProcessSink();
  /// The in-process delivery into the service (the default sink's parts).
  void DeliverInProcess(const sim::DeviceMeasurement& m);

  sim::SimWorld& World() { return *world_; }
  HoloNavService& Service() { return *service_; }
  /// The whole mesh goes out again at the next step (an app that (re)connects sends its map).
  void ResendFullMesh() {
    full_mesh_sent_ = false;
    next_mesh_s_ = 0.0;
  }
  /// Steps the service's robot loop for `seconds` of robot time.
  void RunFor(double seconds);
  /// Steps until `done` or `timeout_s`; true when done.
  bool RunUntil(const std::function<bool()>& done, double timeout_s);
  /// The mesh as the device sees it now (true walls through its drift), world frame; with a
  /// radius, only the triangles whose centroid is that close to the device (horizontally).
  geometry::TriangleMesh MeshSeenNow(double radius_m = 0.0) const;

 private:
  SimService() = default;
  std::unique_ptr<nav::OccupancyGrid> grid_;
  std::unique_ptr<sim::SimWorld> world_;
  std::unique_ptr<HoloNavService> service_;
  geometry::TriangleMesh mesh_in_world_;  ///< without drift
  DeviceSink sink_;
  std::atomic<double> next_mesh_s_{0.0};  // atomics: ResendFullMesh may come from another thread
  double mesh_period_s_ = 5.0;
  double mesh_update_radius_m_ = 8.0;
  std::atomic<bool> full_mesh_sent_{false};
  std::atomic<bool> interrupted_{false};
};

}  // namespace holonav::service
