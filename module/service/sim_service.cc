#include "service/sim_service.h"

namespace holonav::service {

Result<std::unique_ptr<SimService>> SimService::Create(const ServiceOptions& service_options,
                                                       const SimServiceOptions& options) {
  auto site = sim::SimSite::Create(service_options.map_yaml, options);
  if (!site) return Error{site.error()};
  std::unique_ptr<SimService> s(new SimService());
  s->site_ = std::move(site).value();
  sim::SimWorld& world = s->site_->World();
  SimService* raw = s.get();
  Robot robot{world.pepper,
              world.memory,
              world.tablet,
              world.clock,
              [raw] { raw->interrupted_ = true; },
              [raw] { raw->interrupted_ = false; }};
  world.pepper.SetInterruptCheck([raw] { return raw->interrupted_.load(); });
  auto service = HoloNavService::Create(robot, service_options);
  if (!service) return Error{service.error()};
  s->service_ = std::move(service).value();
  s->SetDeviceSink(s->InProcessSink());
  return s;
}

DeviceSink SimService::InProcessSink() {
  return {[this](const sim::DeviceMeasurement& m) { DeliverInProcess(m); },
          [this](const geometry::TriangleMesh& mesh) { service_->OnMesh(mesh); }};
}

void SimService::DeliverInProcess(const sim::DeviceMeasurement& m) {
  service_->OnTracking(m.sample.tracking_ok ? "PositionalTrackingActive"
                                            : "PositionalTrackingInhibited");
  service_->OnFloor(m.floor_plane_world);
  service_->OnDevicePose(m.sample.stamp, m.sample.received, m.sample.world_T_device);
}

void SimService::RunFor(double seconds) {
  const double end = World().pepper.Now() + seconds;
  while (World().pepper.Now() < end) service_->Step();
}

bool SimService::RunUntil(const std::function<bool()>& done, double timeout_s) {
  const double end = World().pepper.Now() + timeout_s;
  while (!done()) {
    if (World().pepper.Now() >= end) return false;
    service_->Step();
  }
  return true;
}

}  // namespace holonav::service
