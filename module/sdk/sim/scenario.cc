#include "sdk/sim/scenario.h"

#include <functional>
#include <map>

#include "common/atomic_file.h"
#include "io/json_fields.h"
#include "io/pose_json.h"

namespace holonav::sim {

using nlohmann::json;

namespace {

using Setter = std::function<Status(const json& value, const std::string& path)>;

Setter Number(double* target) {
  return [target](const json& v, const std::string& path) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      return Status::Failure(path + ": not a finite number");
    }
    *target = v.get<double>();
    return Status::Ok();
  };
}

Setter Integer(int* target) {
  return [target](const json& v, const std::string& path) {
    if (!v.is_number_integer()) return Status::Failure(path + ": not an integer");
    *target = v.get<int>();
    return Status::Ok();
  };
}

Setter Boolean(bool* target) {
  return [target](const json& v, const std::string& path) {
    if (!v.is_boolean()) return Status::Failure(path + ": not true or false");
    *target = v.get<bool>();
    return Status::Ok();
  };
}

/// An array of arrays of `width` finite numbers.
Result<std::vector<std::vector<double>>> Rows(const json& v, std::size_t width,
                                              const std::string& path) {
  if (!v.is_array()) return Error{path + ": not an array"};
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string where = path + "[" + std::to_string(i) + "]";
    if (!v[i].is_array() || v[i].size() != width) {
      return Error{where + ": expected " + std::to_string(width) + " numbers"};
    }
    std::vector<double> row;
    for (const json& x : v[i]) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) return Error{where + ": not finite"};
      row.push_back(x.get<double>());
    }
    rows.push_back(row);
  }
  return rows;
}

Status ApplySection(const json& section, const std::string& name,
                    const std::map<std::string, Setter>& setters) {
  if (!section.is_object()) return Status::Failure(name + ": not an object");
  for (const auto& [key, value] : section.items()) {
    const auto it = setters.find(key);
    if (it == setters.end()) {
      std::string known;
      for (const auto& [k, unused] : setters) known += (known.empty() ? "" : ", ") + k;
      return Status::Failure(name + "." + key + ": unknown key (known: " + known + ")");
    }
    if (Status s = it->second(value, name + "." + key); !s.ok) return s;
  }
  return Status::Ok();
}

}  // namespace

Status ApplyScenario(const json& scenario, SimWorldOptions& options) {
  if (!scenario.is_object()) return Status::Failure("scenario: not a JSON object");
  SimPepperOptions& p = options.pepper;
  SimHoloLensOptions& h = options.hololens;
  SpatialMeshOptions& m = options.mesh;
  const std::map<std::string, Setter> pepper = {
      {"physics_dt_s", Number(&p.physics_dt_s)},
      {"servo_time_constant_s", Number(&p.servo_time_constant_s)},
      {"encoder_lag_s", Number(&p.encoder_lag_s)},
      {"encoder_noise_rad", Number(&p.encoder_noise_rad)},
      {"encoder_bits", Integer(&p.encoder_bits)},
      {"sway_gain_s2", Number(&p.sway_gain_s2)},
      {"sway_filter_s", Number(&p.sway_filter_s)},
      {"max_linear_speed", Number(&p.max_linear_speed)},
      {"max_angular_speed", Number(&p.max_angular_speed)},
      {"max_linear_accel", Number(&p.max_linear_accel)},
      {"max_angular_accel", Number(&p.max_angular_accel)},
      {"odom_slip_linear", Number(&p.odom_slip_linear)},
      {"odom_slip_angular", Number(&p.odom_slip_angular)},
      {"slip_correlation_s", Number(&p.slip_correlation_s)},
      {"robot_radius_m", Number(&p.robot_radius_m)},
      {"real_time", Boolean(&p.real_time)},
      {"initial_map_pose",
       [&p](const json& v, const std::string& path) {
         auto rows = Rows(json::array({v}), 3, path);
         if (!rows) return Status::Failure(rows.error());
         p.initial_map_pose = Eigen::Vector3d((*rows)[0][0], (*rows)[0][1], (*rows)[0][2]);
         return Status::Ok();
       }},
  };
  const std::map<std::string, Setter> hololens = {
      {"rate_hz", Number(&h.rate_hz)},
      {"latency_s", Number(&h.latency_s)},
      {"latency_jitter_s", Number(&h.latency_jitter_s)},
      {"clock_offset_s", Number(&h.clock_offset_s)},
      {"position_noise_m", Number(&h.position_noise_m)},
      {"rotation_noise_rad", Number(&h.rotation_noise_rad)},
      {"drift_fraction", Number(&h.drift_fraction)},
      {"yaw_drift_rad_per_m", Number(&h.yaw_drift_rad_per_m)},
      {"drift_travel_slack_m", Number(&h.drift_travel_slack_m)},
      {"drift_direction_correlation_m", Number(&h.drift_direction_correlation_m)},
      {"floor_plane_normal_noise_rad", Number(&h.floor_plane_normal_noise_rad)},
      {"floor_plane_height_noise_m", Number(&h.floor_plane_height_noise_m)},
      {"floor_plane_period_s", Number(&h.floor_plane_period_s)},
      {"world_origin_height_m", Number(&h.world_origin_height_m)},
      {"head_T_device",
       [&h](const json& v, const std::string& path) {
         auto pose = io::PoseFromJson(v, path);
         if (!pose) return Status::Failure(pose.error());
         h.head_T_device = *pose;
         return Status::Ok();
       }},
      {"map_T_world",
       [&h](const json& v, const std::string& path) {
         auto rows = Rows(json::array({v}), 3, path);
         if (!rows) return Status::Failure(rows.error());
         h.map_T_world_planar = Eigen::Vector3d((*rows)[0][0], (*rows)[0][1], (*rows)[0][2]);
         return Status::Ok();
       }},
      {"losses",
       [&h](const json& v, const std::string& path) {
         auto rows = Rows(v, 2, path);
         if (!rows) return Status::Failure(rows.error());
         h.losses.clear();
         for (const auto& r : *rows) h.losses.push_back({r[0], r[1]});
         return Status::Ok();
       }},
      {"jumps",
       [&h](const json& v, const std::string& path) {
         auto rows = Rows(v, 4, path);
         if (!rows) return Status::Failure(rows.error());
         h.jumps.clear();
         for (const auto& r : *rows) h.jumps.push_back({r[0], r[1], r[2], r[3]});
         return Status::Ok();
       }},
  };
  const std::map<std::string, Setter> mesh = {
      {"wall_height_m", Number(&m.wall_height_m)},
      {"vertex_noise_m", Number(&m.vertex_noise_m)},
      {"hole_fraction", Number(&m.hole_fraction)},
      {"floor_patch_m", Number(&m.floor_patch_m)},
      {"furniture_per_100m2", Number(&m.changes.furniture_per_100m2)},
      {"people_per_100m2", Number(&m.changes.people_per_100m2)},
      {"glass_per_100m", Number(&m.changes.glass_per_100m)},
      {"door_leaves_per_100m", Number(&m.changes.door_leaves_per_100m)},
      {"scale_error", Number(&m.changes.scale_error)},
  };
  const std::map<std::string, const std::map<std::string, Setter>*> sections = {
      {"pepper", &pepper}, {"hololens", &hololens}, {"mesh", &mesh}};
  for (const auto& [key, value] : scenario.items()) {
    const auto it = sections.find(key);
    if (it == sections.end()) {
      return Status::Failure(key + ": unknown section (pepper, hololens or mesh)");
    }
    if (Status s = ApplySection(value, key, *it->second); !s.ok) return s;
  }
  return options.Validate();
}

Status ApplyScenarioFile(const std::string& path, SimWorldOptions& options) {
  auto text = common::ReadFile(path);
  if (!text) return Status::Failure(text.error());
  auto j = io::ParseJson(*text, path);
  if (!j) return Status::Failure(j.error());
  if (Status s = ApplyScenario(*j, options); !s.ok) return Status::Failure(path + ": " + s.message);
  return Status::Ok();
}

}  // namespace holonav::sim
