#include "service/status_json.h"

#include <cmath>

#include "io/pose_json.h"

namespace holonav::service {

namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json Triple(const Eigen::Vector3d& v) {
  return {Number(v.x()), Number(v.y()), Number(v.z())};
}

nlohmann::json OptionalTriple(const std::optional<Eigen::Vector3d>& v) {
  return v ? Triple(*v) : nlohmann::json();
}

}  // namespace

nlohmann::json CalibrationToJson(const CalibrationStatus& c) {
  nlohmann::json j{{"state", CalibrationStateName(c.state)},
                   {"method", c.method},
                   {"progress", Number(c.progress)},
                   {"step", c.step},
                   {"last_error", c.last_error},
                   {"result", nullptr}};
  if (c.result) {
    nlohmann::json residuals = nlohmann::json::object();
    for (const auto& [term, rms] : c.result->residual_rms) residuals[term] = Number(rms);
    j["result"] = {{"method", c.result->method},
                   {"created", c.result->created},
                   {"head_T_device", io::PoseToJson(c.result->head_T_device)},
                   {"stddev_translation_m", Triple(c.result->stddev_translation_m)},
                   {"stddev_rotation_rad", Triple(c.result->stddev_rotation_rad)},
                   {"residual_rms", residuals}};
  }
  return j;
}

nlohmann::json AlignmentToJson(const AlignmentStatus& a) {
  return {{"aligned", a.aligned},
          {"map_T_world", Triple(a.map_T_world)},
          {"inlier_ratio", Number(a.inlier_ratio)},
          {"residual_rms_m", Number(a.residual_rms_m)},
          {"reanchors", a.reanchors}};
}

nlohmann::json StatusToJson(const ServiceStatus& s) {
  nlohmann::json path = nlohmann::json::array();
  for (const auto& p : s.navigation.path) path.push_back({Number(p.x()), Number(p.y())});
  return {{"state", s.state},
          {"reason", s.reason},
          {"time_s", Number(s.time_s)},
          {"device",
           {{"connected", s.device.connected},
            {"tracking", s.device.tracking},
            {"poses", s.device.poses}}},
          {"calibration", CalibrationToJson(s.calibration)},
          {"alignment", AlignmentToJson(s.alignment)},
          {"localization",
           {{"state", s.localization.state},
            {"reason", s.localization.reason},
            {"map_T_foot", OptionalTriple(s.localization.map_T_foot)},
            {"world_T_foot", OptionalTriple(s.localization.world_T_foot)},
            {"map_T_device", OptionalTriple(s.localization.map_T_device)},
            {"encoder_lag_ms", Number(1000.0 * s.localization.encoder_lag_s.value_or(NAN))},
            {"encoder_lag_sigma_ms", Number(1000.0 * s.localization.encoder_lag_sigma_s)},
            {"lag_measurements", s.localization.lag_measurements}}},
          {"navigation",
           {{"state", NavigationStateName(s.navigation.state)},
            {"goal", OptionalTriple(s.navigation.goal)},
            {"path", path},
            {"last_result", s.navigation.last_result},
            {"waiting", s.navigation.waiting},
            {"sensors", s.navigation.sensors},
            {"sensor_age_s", Number(s.navigation.sensor_age_s)},
            {"obstacle_cells", s.navigation.obstacle_cells},
            {"replans", s.navigation.replans}}}};
}

}  // namespace holonav::service
