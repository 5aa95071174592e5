#include "service/sim_service.h"

#include "map/map_io.h"
#include "sdk/sim/spatial_mesh.h"

namespace holonav::service {

Result<std::unique_ptr<SimService>> SimService::Create(const ServiceOptions& service_options,
                                                       const SimServiceOptions& options) {
  auto grid = nav::LoadMapServerMap(service_options.map_yaml);
  if (!grid) return Error{"cannot load the floor map: " + grid.error()};
  std::unique_ptr<SimService> s(new SimService());
  s->grid_ = std::make_unique<nav::OccupancyGrid>(std::move(*grid));
  sim::SimWorldOptions world_options;
  world_options.SetSeed(options.seed);
  world_options.pepper.real_time = options.real_time;
  world_options.pepper.time_scale = options.time_scale;
  world_options.pepper.initial_map_pose = options.initial_map_pose;
  const nav::OccupancyGrid* map = s->grid_.get();
  world_options.pepper.is_occupied = [map](double x, double y) {
    const auto c = map->CellAt(x, y);
    return !c || map->At(*c) != nav::kFree;
  };
  world_options.hololens.map_T_world_planar = options.map_T_world_planar;
  if (Status st = world_options.Validate(); !st.ok) return Error{st.message};
  s->world_ = std::make_unique<sim::SimWorld>(world_options);
  s->mesh_in_world_ = sim::MakeSpatialMesh(
      *s->grid_, s->world_->hololens.Options().MapTWorld().inverse(Eigen::Isometry),
      world_options.mesh);
  s->mesh_period_s_ = options.mesh_period_s;
  s->mesh_update_radius_m_ = options.mesh_update_radius_m;

  SimService* raw = s.get();
  Robot robot{s->world_->pepper,
              s->world_->memory,
              s->world_->tablet,
              s->world_->clock,
              [raw] { raw->interrupted_ = true; },
              [raw] { raw->interrupted_ = false; }};
  s->world_->pepper.SetInterruptCheck([raw] { return raw->interrupted_.load(); });
  auto service = HoloNavService::Create(robot, service_options);
  if (!service) return Error{service.error()};
  s->service_ = std::move(service).value();
  s->SetDeviceSink(s->InProcessSink());
  // The mesh goes out on the robot's clock, from a step listener like the device's poses.
  s->world_->pepper.AddStepListener([raw](double now) {
    if (now + 1e-9 < raw->next_mesh_s_ || !raw->sink_.mesh) return;
    raw->next_mesh_s_ = now + raw->mesh_period_s_;
    raw->sink_.mesh(raw->MeshSeenNow(raw->full_mesh_sent_ ? raw->mesh_update_radius_m_ : 0.0));
    raw->full_mesh_sent_ = true;
  });
  s->world_->pepper.wakeUp();
  return s;
}

DeviceSink SimService::InProcessSink() {
  return {[this](const sim::DeviceMeasurement& m) { DeliverInProcess(m); },
          [this](const geometry::TriangleMesh& mesh) { service_->OnMesh(mesh); }};
}

void SimService::SetDeviceSink(DeviceSink sink) {
  sink_ = std::move(sink);
  world_->hololens.SetListener([this](const sim::DeviceMeasurement& m) {
    if (sink_.pose) sink_.pose(m);
  });
}

void SimService::DeliverInProcess(const sim::DeviceMeasurement& m) {
  service_->OnTracking(m.sample.tracking_ok ? "PositionalTrackingActive"
                                            : "PositionalTrackingInhibited");
  service_->OnFloor(m.floor_plane_world);
  service_->OnDevicePose(m.sample.stamp, m.sample.received, m.sample.world_T_device);
}

void SimService::RunFor(double seconds) {
  const double end = world_->pepper.Now() + seconds;
  while (world_->pepper.Now() < end) service_->Step();
}

bool SimService::RunUntil(const std::function<bool()>& done, double timeout_s) {
  const double end = world_->pepper.Now() + timeout_s;
  while (!done()) {
    if (world_->pepper.Now() >= end) return false;
    service_->Step();
  }
  return true;
}

geometry::TriangleMesh SimService::MeshSeenNow(double radius_m) const {
  const Eigen::Isometry3d& E = world_->hololens.DriftTransform();
  const Eigen::Vector2d device = world_->hololens.TrueWorldTDevice().translation().head<2>();
  geometry::TriangleMesh seen;
  std::vector<int> index(mesh_in_world_.vertices.size(), -1);
  for (const auto& t : mesh_in_world_.triangles) {
    if (radius_m > 0.0) {
      const Eigen::Vector3d centroid =
          (mesh_in_world_.vertices[t[0]] + mesh_in_world_.vertices[t[1]] +
           mesh_in_world_.vertices[t[2]]) /
          3.0;
      if ((centroid.head<2>() - device).norm() > radius_m) continue;
    }
    auto& out = seen.triangles.emplace_back();
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t>(t[k]);
      if (index[v] < 0) {
        index[v] = static_cast<int>(seen.vertices.size());
        seen.vertices.push_back(E * mesh_in_world_.vertices[v]);
      }
      out[k] = static_cast<std::uint32_t>(index[v]);
    }
  }
  return seen;
}

}  // namespace holonav::service
