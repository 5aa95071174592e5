#pragma once
// A simulated site: the floor map, one SimWorld on it (Pepper with the HoloLens on its head),
// and the spatial mesh of the map's walls as the HoloLens sees it (through its drift:
// docs/simulation.md), sent every mesh_period_s as a real device's spatial map updates. What
// the device sends goes to a sink (the service in process, or a simulated companion app over a
// websocket). The service runs on it in service/sim_service.h; the fake NAOqi serves it over
// libqi (sdk/naoqi/fake_naoqi.h). Not thread-safe: one thread steps the world.

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"
#include "sdk/sim/sim_base_sensors.h"
#include "sdk/sim/sim_world.h"
#include "sdk/sim/site_obstacles.h"

namespace holonav::sim {

struct SimSiteOptions {
  std::uint64_t seed = 1;
  bool real_time = false;   ///< pace to the wall clock
  double time_scale = 0.0;  ///< without real_time: this many times the wall clock (0: no pacing)
  Eigen::Vector3d initial_map_pose = Eigen::Vector3d(40.0, 45.0, -2.0);  ///< willow's corridor
  Eigen::Vector3d map_T_world_planar = Eigen::Vector3d(1.0, 2.0, 0.3);   ///< the device's world
  double mesh_period_s = 5.0;  ///< the mesh (as seen through the drift) is resent this often
  /// The first mesh is the whole map's; each resend holds the surfaces within this distance
  /// of the device (a HoloLens updates what it sees): 0.4 MB instead of willow's 7.5 MB.
  double mesh_update_radius_m = 8.0;
  /// Boxes and walking people the floor map does not have: in the lasers, the sonars, the
  /// collision check and the mesh (sdk/sim/site_obstacles.h). None by default.
  SiteObstaclesOptions obstacles;
  SimBaseSensorsOptions sensors;  ///< the base's lasers and sonars
};

/// What the simulated HoloLens sends, as the companion app would.
struct DeviceSink {
  std::function<void(const DeviceMeasurement&)> pose;       ///< every measurement (60 Hz)
  std::function<void(const geometry::TriangleMesh&)> mesh;  ///< every mesh_period_s
};

class SimSite {
 public:
  /// The world on the floor map `map_yaml` (map_server YAML); Pepper is awake.
  static Result<std::unique_ptr<SimSite>> Create(const std::string& map_yaml,
                                                 const SimSiteOptions& options);

  SimWorld& World() { return *world_; }
  const SimWorld& World() const { return *world_; }
  const nav::OccupancyGrid& Grid() const { return *grid_; }
  /// The boxes and people on the floor (none: empty options).
  const SiteObstacles& Obstacles() const { return *obstacles_; }
  const SimBaseSensors& BaseSensors() const { return *sensors_; }
  SimBaseSensors& BaseSensors() { return *sensors_; }
  /// Where the device's data go from the next step on. An empty sink: the device is gone.
  void SetDeviceSink(DeviceSink sink);
  /// The whole mesh goes out again at the next step (an app that (re)connects sends its map).
  /// Any thread.
  void ResendFullMesh() {
    full_mesh_sent_ = false;
    next_mesh_s_ = 0.0;
  }
  /// The mesh as the device sees it now (true walls and, where they are now, the boxes and
  /// people, through its drift), world frame; with a radius, only the triangles whose centroid
  /// is that close to the device (horizontally).
  geometry::TriangleMesh MeshSeenNow(double radius_m = 0.0) const;

 private:
  SimSite() = default;
  std::unique_ptr<nav::OccupancyGrid> grid_;
  std::unique_ptr<SimWorld> world_;
  std::unique_ptr<SiteObstacles> obstacles_;
  std::unique_ptr<SimBaseSensors> sensors_;
  geometry::TriangleMesh mesh_in_world_;  ///< without drift
  DeviceSink sink_;
  std::atomic<double> next_mesh_s_{0.0};
  double mesh_period_s_ = 5.0;
  double mesh_update_radius_m_ = 8.0;
  std::atomic<bool> full_mesh_sent_{false};
};

}  // namespace holonav::sim
