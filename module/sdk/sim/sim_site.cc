#include "sdk/sim/sim_site.h"

#include "map/map_io.h"
#include "sdk/sim/spatial_mesh.h"

namespace holonav::sim {

Result<std::unique_ptr<SimSite>> SimSite::Create(const std::string& map_yaml,
                                                 const SimSiteOptions& options) {
  auto grid = nav::LoadMapServerMap(map_yaml);
  if (!grid) return Error{"cannot load the floor map: " + grid.error()};
  std::unique_ptr<SimSite> s(new SimSite());
  s->grid_ = std::make_unique<nav::OccupancyGrid>(std::move(*grid));
  SimWorldOptions world_options;
  world_options.SetSeed(options.seed);
  world_options.pepper.real_time = options.real_time;
  world_options.pepper.time_scale = options.time_scale;
  world_options.pepper.initial_map_pose = options.initial_map_pose;
  if (Status st = options.obstacles.Validate(); !st.ok) return Error{st.message};
  if (Status st = options.sensors.Validate(); !st.ok) return Error{st.message};

  const nav::OccupancyGrid* map = s->grid_.get();
  SimSite* site = s.get();
  // The base collides with the map's walls and with the boxes and people where they are now
  // (the world is created before the first step, so the clock is there when this is called).
  world_options.pepper.is_occupied = [map, site](double x, double y) {
    const auto c = map->CellAt(x, y);
    if (!c || map->At(*c) != nav::kFree) return true;
    return site->obstacles_->Occupied(Eigen::Vector2d(x, y), site->world_->pepper.Now());
  };
  world_options.hololens.map_T_world_planar = options.map_T_world_planar;
  if (Status st = world_options.Validate(); !st.ok) return Error{st.message};
  s->world_ = std::make_unique<SimWorld>(world_options);
  // The changed site's clutter (furniture, people, door leaves: sim::SiteChanges) is in the mesh
  // only; what stands in the world for the lasers, the sonars and the collision check is
  // options.obstacles (docs/simulation.md).
  SiteObstaclesOptions obstacles = options.obstacles;
  s->mesh_in_world_ =
      MakeSpatialMesh(*s->grid_, s->world_->hololens.Options().MapTWorld().inverse(Eigen::Isometry),
                      world_options.mesh);
  s->obstacles_ = std::make_unique<SiteObstacles>(obstacles);
  s->sensors_ =
      std::make_unique<SimBaseSensors>(options.sensors, sdk::BaseSensorSpec{}, *s->grid_,
                                       s->obstacles_.get(), s->world_->pepper, s->world_->memory);
  // People keep 0.8 m from the robot (its 0.25 m radius, their half-width and a step), and step
  // round it on the map's free floor.
  const SiteObstacles::Walkable walkable = OnFreeFloor(*map);
  s->world_->pepper.AddStepListener([site, walkable](double now) {
    const Eigen::Vector3d robot = site->world_->pepper.TrueMapTFoot().translation();
    site->obstacles_->StepWalkers(site->world_->pepper.StepSeconds(), robot.head<2>(), 0.8,
                                  walkable);
    site->sensors_->OnStep(now);
  });
  s->mesh_period_s_ = options.mesh_period_s;
  s->mesh_update_radius_m_ = options.mesh_update_radius_m;
  // The mesh goes out on the robot's clock, from a step listener like the device's poses.
  SimSite* raw = s.get();
  s->world_->pepper.AddStepListener([raw](double now) {
    if (now + 1e-9 < raw->next_mesh_s_ || !raw->sink_.mesh) return;
    raw->next_mesh_s_ = now + raw->mesh_period_s_;
    raw->sink_.mesh(raw->MeshSeenNow(raw->full_mesh_sent_ ? raw->mesh_update_radius_m_ : 0.0));
    raw->full_mesh_sent_ = true;
  });
  s->world_->pepper.wakeUp();
  return s;
}

void SimSite::SetDeviceSink(DeviceSink sink) {
  sink_ = std::move(sink);
  world_->hololens.SetListener([this](const DeviceMeasurement& m) {
    if (sink_.pose) sink_.pose(m);
  });
}

geometry::TriangleMesh SimSite::MeshSeenNow(double radius_m) const {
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
  // The boxes and people where they stand now (no holes: they are close to the device).
  const Eigen::Isometry3d world_T_map =
      world_->hololens.Options().MapTWorld().inverse(Eigen::Isometry);
  for (const BoxObstacle& b : obstacles_->BoxesAt(world_->pepper.Now())) {
    const Eigen::Vector2d centre_in_world =
        (world_T_map * Eigen::Vector3d(b.centre.x(), b.centre.y(), 0)).head<2>();
    if (radius_m > 0.0 && (centre_in_world - device).norm() > radius_m) continue;
    AppendBoxMesh(b, E * world_T_map, seen);
  }
  return seen;
}

}  // namespace holonav::sim
