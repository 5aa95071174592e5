#pragma once
// The HoloNav service on the simulated Pepper (the mocked SDK): what tests, `holonav --sim` and
// `./run demo` run. The service runs on a sim::SimSite (the floor map's world, the HoloLens on
// Pepper's head and its spatial mesh: sdk/sim/sim_site.h). The device's data reach the service
// either in process (tests) or through a sink the caller sets (the simulated companion app over
// the websocket, in `holonav --sim`).
// Not thread-safe beyond the service's own guarantees: one thread steps the world.

#include <atomic>
#include <functional>
#include <memory>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "sdk/sim/sim_site.h"
#include "service/holonav_service.h"

namespace holonav::service {

using SimServiceOptions = sim::SimSiteOptions;
using DeviceSink = sim::DeviceSink;

class SimService {
 public:
  /// `service_options.map_yaml` is the world's map too.
  static Result<std::unique_ptr<SimService>> Create(const ServiceOptions& service_options,
                                                    const SimServiceOptions& options);
  /// Replaces the in-process delivery (call before stepping). An empty sink: the device is gone.
  void SetDeviceSink(DeviceSink sink) { site_->SetDeviceSink(std::move(sink)); }
  /// The in-process delivery (the default): poses, floor, tracking and mesh into the service.
  DeviceSink InProcessSink();
  /// The in-process delivery into the service (the default sink's parts).
  void DeliverInProcess(const sim::DeviceMeasurement& m);

  sim::SimWorld& World() { return site_->World(); }
  sim::SimSite& Site() { return *site_; }
  HoloNavService& Service() { return *service_; }
  /// The whole mesh goes out again at the next step (an app that (re)connects sends its map).
  void ResendFullMesh() { site_->ResendFullMesh(); }
  /// Steps the service's robot loop for `seconds` of robot time.
  void RunFor(double seconds);
  /// Steps until `done` or `timeout_s`; true when done.
  bool RunUntil(const std::function<bool()>& done, double timeout_s);
  /// The mesh as the device sees it now: sim::SimSite::MeshSeenNow.
  geometry::TriangleMesh MeshSeenNow(double radius_m = 0.0) const {
    return site_->MeshSeenNow(radius_m);
  }

 private:
  SimService() = default;
  std::unique_ptr<sim::SimSite> site_;
  std::unique_ptr<HoloNavService> service_;
  std::atomic<bool> interrupted_{false};
};

}  // namespace holonav::service
