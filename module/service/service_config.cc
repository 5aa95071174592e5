#include "service/service_config.h"

#include <set>

#include "io/json_fields.h"
#include "io/pose_json.h"

namespace holonav::service {

namespace {

using nlohmann::json;

std::string Resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || path[0] == '/' || base_dir.empty()) return path;
  return base_dir + "/" + path;
}

/// Reads the keys of one JSON object, refusing keys it does not know.
class Section {
 public:
  Section(const json& j, std::string where) : j_(j), where_(std::move(where)) {}

  Status CheckKnown(const std::set<std::string>& known) const {
    if (!j_.is_object()) return Status::Failure(Name() + "must be an object");
    for (const auto& [key, value] : j_.items()) {
      if (!known.count(key)) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        return Status::Failure(io::FieldPath(where_, key) + ": unknown key (known: " + list + ")");
      }
    }
    return Status::Ok();
  }
  Status Number(const std::string& key, double lo, double hi, double* out) const {
    if (!j_.contains(key)) return Status::Ok();
    auto v = io::FiniteNumber(j_, key, where_);
    if (!v) return Status::Failure(v.error());
    if (*v < lo || *v > hi) {
      return Status::Failure(io::FieldPath(where_, key) + ": " + std::to_string(*v) +
                             " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) +
                             "]");
    }
    *out = *v;
    return Status::Ok();
  }
  Status Integer(const std::string& key, int lo, int hi, int* out) const {
    double v = *out;
    if (Status s = Number(key, lo, hi, &v); !s.ok) return s;
    if (v != static_cast<int>(v))
      return Status::Failure(io::FieldPath(where_, key) + ": must be an integer");
    *out = static_cast<int>(v);
    return Status::Ok();
  }
  Status String(const std::string& key, std::string* out) const {
    if (!j_.contains(key)) return Status::Ok();
    auto v = io::String(j_, key, where_);
    if (!v) return Status::Failure(v.error());
    *out = *v;
    return Status::Ok();
  }
  Status Bool(const std::string& key, bool* out) const {
    if (!j_.contains(key)) return Status::Ok();
    if (!j_[key].is_boolean())
      return Status::Failure(io::FieldPath(where_, key) + ": must be true or false");
    *out = j_[key].get<bool>();
    return Status::Ok();
  }
  Status Strings(const std::string& key, std::vector<std::string>* out) const {
    if (!j_.contains(key)) return Status::Ok();
    const json& a = j_[key];
    if (!a.is_array())
      return Status::Failure(io::FieldPath(where_, key) + ": must be a list of strings");
    out->clear();
    for (const auto& e : a) {
      if (!e.is_string())
        return Status::Failure(io::FieldPath(where_, key) + ": must be a list of strings");
      out->push_back(e.get<std::string>());
    }
    return Status::Ok();
  }
  bool Has(const std::string& key) const { return j_.contains(key); }
  const json& operator[](const std::string& key) const { return j_[key]; }
  std::string Path(const std::string& key) const { return io::FieldPath(where_, key); }

 private:
  std::string Name() const { return where_.empty() ? "the config " : where_ + ": "; }
  const json& j_;
  std::string where_;
};

#define HOLONAV_TRY(expr)                                     \
  do {                                                        \
    if (Status s_ = (expr); !s_.ok) return Error{s_.message}; \
  } while (false)

}  // namespace

Result<HoloNavConfig> ConfigFromJson(const json& j, const std::string& base_dir) {
  HoloNavConfig c;
  const Section top(j, "");
  HOLONAV_TRY(top.CheckKnown({"map", "calibration_file", "token_file", "bridge", "http", "robot",
                              "obstacles", "calibration", "navigation", "nominal_head_T_device",
                              "web_url", "operator_key_file", "localization"}));
  HOLONAV_TRY(top.String("map", &c.service.map_yaml));
  if (c.service.map_yaml.empty()) return Error{"map: missing (the floor map's map_server YAML)"};
  c.service.map_yaml = Resolve(base_dir, c.service.map_yaml);
  HOLONAV_TRY(top.String("calibration_file", &c.service.calibration_path));
  c.service.calibration_path = Resolve(base_dir, c.service.calibration_path);
  HOLONAV_TRY(top.String("token_file", &c.token_path));
  c.token_path = Resolve(base_dir, c.token_path);
  HOLONAV_TRY(top.String("operator_key_file", &c.operator_key_path));
  c.operator_key_path = Resolve(base_dir, c.operator_key_path);
  HOLONAV_TRY(top.String("web_url", &c.service.web_url));
  if (top.Has("nominal_head_T_device")) {
    auto pose = io::PoseFromJson(j["nominal_head_T_device"], "nominal_head_T_device");
    if (!pose) return Error{pose.error()};
    c.service.nominal_head_T_device = *pose;
  }
  if (top.Has("bridge")) {
    const Section b(j["bridge"], "bridge");
    HOLONAV_TRY(
        b.CheckKnown({"address", "port", "allowed_origins", "tls_certificate", "tls_private_key",
                      "auth_timeout_s", "max_connections_per_address", "max_connections"}));
    HOLONAV_TRY(b.Number("auth_timeout_s", 1.0, 600.0, &c.bridge.auth_timeout_s));
    HOLONAV_TRY(
        b.Integer("max_connections_per_address", 1, 1024, &c.bridge.max_connections_per_address));
    HOLONAV_TRY(b.Integer("max_connections", 1, 4096, &c.bridge.max_connections));
    HOLONAV_TRY(b.String("address", &c.bridge.address));
    HOLONAV_TRY(b.Integer("port", 0, 65535, &c.bridge.port));
    HOLONAV_TRY(b.Strings("allowed_origins", &c.bridge.allowed_origins));
    HOLONAV_TRY(b.String("tls_certificate", &c.bridge.tls_certificate));
    HOLONAV_TRY(b.String("tls_private_key", &c.bridge.tls_private_key));
    if (c.bridge.tls_certificate.empty() != c.bridge.tls_private_key.empty())
      return Error{"bridge: tls_certificate and tls_private_key go together"};
    c.bridge.tls_certificate = Resolve(base_dir, c.bridge.tls_certificate);
    c.bridge.tls_private_key = Resolve(base_dir, c.bridge.tls_private_key);
  }
  if (top.Has("http")) {
    const Section h(j["http"], "http");
    HOLONAV_TRY(h.CheckKnown({"address", "port", "web_root", "public_url", "request_timeout_s",
                              "max_connections_per_address", "max_connections"}));
    HOLONAV_TRY(h.Number("request_timeout_s", 1.0, 600.0, &c.http.request_timeout_s));
    HOLONAV_TRY(
        h.Integer("max_connections_per_address", 1, 1024, &c.http.max_connections_per_address));
    HOLONAV_TRY(h.Integer("max_connections", 1, 4096, &c.http.max_connections));
    HOLONAV_TRY(h.String("public_url", &c.http.public_url));
    HOLONAV_TRY(h.String("address", &c.http.address));
    HOLONAV_TRY(h.Integer("port", 0, 65535, &c.http.port));
    HOLONAV_TRY(h.String("web_root", &c.http.web_root));
  }
  c.http.web_root = Resolve(base_dir, c.http.web_root);
  if (top.Has("robot")) {
    const Section r(j["robot"], "robot");
    HOLONAV_TRY(r.CheckKnown({"radius_m", "footprint_padding_m", "inflation_radius_m", "max_speed",
                              "max_angular_speed", "goal_tolerance_m", "goal_tolerance_rad"}));
    // The costmap's inscribed radius is the base's radius plus its padding.
    double radius_m = c.service.costmap.inscribed_radius_m - c.service.footprint_padding_m;
    HOLONAV_TRY(r.Number("radius_m", 0.05, 1.0, &radius_m));
    HOLONAV_TRY(r.Number("footprint_padding_m", 0.0, 0.5, &c.service.footprint_padding_m));
    c.service.costmap.inscribed_radius_m = radius_m + c.service.footprint_padding_m;
    c.service.dwa.robot_radius_m = radius_m;
    HOLONAV_TRY(r.Number("inflation_radius_m", 0.05, 3.0, &c.service.costmap.inflation_radius_m));
    HOLONAV_TRY(r.Number("max_speed", 0.05, 0.55, &c.service.dwa.max_speed));
    HOLONAV_TRY(r.Number("max_angular_speed", 0.1, 2.0, &c.service.dwa.max_wz));
    HOLONAV_TRY(r.Number("goal_tolerance_m", 0.02, 1.0, &c.service.dwa.goal_tolerance_m));
    HOLONAV_TRY(r.Number("goal_tolerance_rad", 0.02, 1.0, &c.service.dwa.goal_tolerance_rad));
    c.service.dwa.max_vy = std::min(c.service.dwa.max_vy, c.service.dwa.max_speed);
  }
  if (top.Has("obstacles")) {
    const Section o(j["obstacles"], "obstacles");
    HOLONAV_TRY(
        o.CheckKnown({"blocked_wait_s", "mover_blocked_wait_s", "no_progress_blocked_s", "decay_s",
                      "mesh_radius_m", "sensor_slow_after_s", "sensor_stop_after_s"}));
    auto& n = c.service.navigation;
    HOLONAV_TRY(o.Number("blocked_wait_s", 0.0, 600.0, &n.blocked_wait_s));
    HOLONAV_TRY(o.Number("mover_blocked_wait_s", 0.0, 3600.0, &n.mover_blocked_wait_s));
    HOLONAV_TRY(o.Number("no_progress_blocked_s", 0.0, 3600.0, &n.no_progress_blocked_s));
    HOLONAV_TRY(o.Number("decay_s", 0.5, 600.0, &n.obstacles.decay_s));
    HOLONAV_TRY(o.Number("mesh_radius_m", 0.0, 10.0, &n.surface_radius_m));
    HOLONAV_TRY(o.Number("sensor_slow_after_s", 0.1, 10.0, &c.service.sensor_slow_after_s));
    HOLONAV_TRY(o.Number("sensor_stop_after_s", 0.1, 30.0, &c.service.sensor_stop_after_s));
    if (c.service.sensor_stop_after_s < c.service.sensor_slow_after_s)
      return Error{"obstacles.sensor_stop_after_s must be >= obstacles.sensor_slow_after_s"};
  }
  if (top.Has("calibration")) {
    const Section k(j["calibration"], "calibration");
    HOLONAV_TRY(k.CheckKnown({"head_yaw_rad", "head_pitch_rad", "spin_angle_rad",
                              "drive_distance_m", "clearance_m", "record_s"}));
    auto& m = c.service.motions;
    HOLONAV_TRY(k.Number("head_yaw_rad", -2.0, 2.0, &m.head_yaw_rad));
    HOLONAV_TRY(k.Number("head_pitch_rad", -0.7, 0.6, &m.head_pitch_rad));
    HOLONAV_TRY(k.Number("spin_angle_rad", -3.0, 3.0, &m.spin_angle_rad));
    HOLONAV_TRY(k.Number("drive_distance_m", 0.1, 3.0, &m.drive_distance_m));
    HOLONAV_TRY(k.Number("record_s", 0.1, 10.0, &m.record_s));
    HOLONAV_TRY(k.Number("clearance_m", 0.0, 2.0, &c.service.calibration_clearance_m));
  }
  if (top.Has("localization")) {
    // The encoder lag's prior (the localizer's start-up: localization/time_alignment.h); a
    // calibration file that measured the lag overrides it.
    const Section l(j["localization"], "localization");
    HOLONAV_TRY(l.CheckKnown({"encoder_lag_s", "encoder_lag_sigma_s"}));
    auto& lag = c.service.localizer.lag;
    double prior = lag.prior_s.value_or(0.06);
    HOLONAV_TRY(l.Number("encoder_lag_s", lag.min_lag_s, lag.max_lag_s, &prior));
    lag.prior_s = prior;
    HOLONAV_TRY(l.Number("encoder_lag_sigma_s", 0.0005, 0.2, &lag.prior_sigma_s));
  }
  if (top.Has("navigation")) {
    const Section n(j["navigation"], "navigation");
    HOLONAV_TRY(n.CheckKnown({"resume_timeout_s", "reanchoring", "device_timeout_s"}));
    HOLONAV_TRY(n.Number("resume_timeout_s", 0.0, 3600.0, &c.service.resume_timeout_s));
    HOLONAV_TRY(n.Number("device_timeout_s", 0.05, 60.0, &c.service.device_timeout_s));
    HOLONAV_TRY(n.Bool("reanchoring", &c.service.reanchoring));
  }
  if (Status s = c.service.Validate(); !s.ok) return Error{s.message};
  return c;
}

Result<HoloNavConfig> LoadConfig(const std::string& path) {
  auto j = io::ReadJsonFile(path);
  if (!j) return Error{j.error()};
  const auto slash = path.find_last_of('/');
  auto config = ConfigFromJson(*j, slash == std::string::npos ? "" : path.substr(0, slash));
  if (!config) return Error{path + ": " + config.error()};
  return config;
}

}  // namespace holonav::service
