#include "io/calibration_log_json.h"

#include "io/calibration_json.h"
#include "io/json_fields.h"
#include "io/pose_json.h"

namespace holonav::io {

using calibration::CalibrationLog;
using calibration::FloorSample;
using calibration::Station;
using calibration::Transition;

namespace {

Result<FloorSample> FloorFromJson(const json& j, const std::string& where) {
  auto height = FiniteNumber(j, "height", where);
  if (!height) return Error{height.error()};
  if (*height < 0.0) return Error{FieldPath(where, "height") + ": negative"};
  if (!j.contains("normal_in_device"))
    return Error{FieldPath(where, "normal_in_device") + ": missing"};
  auto normal = VectorFromJson(j["normal_in_device"], FieldPath(where, "normal_in_device"));
  if (!normal) return Error{normal.error()};
  if (normal->norm() < 1e-6) return Error{FieldPath(where, "normal_in_device") + ": zero vector"};
  return FloorSample{*height, normal->normalized()};
}

}  // namespace

Result<CalibrationLog> CalibrationLogFromJson(const json& j) {
  if (!j.is_object()) return Error{"calibration log: not a JSON object"};
  auto format = String(j, "format", "");
  if (!format) return Error{format.error()};
  if (*format != kCalibrationLogFormat) {
    return Error{"format: unknown format \"" + *format + "\" (expected " + kCalibrationLogFormat +
                 ")"};
  }
  if (!j.contains("stations") || !j["stations"].is_array()) {
    return Error{"stations: missing or not an array"};
  }
  CalibrationLog log;
  const json& stations = j["stations"];
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const std::string where = "stations[" + std::to_string(i) + "]";
    const json& s = stations[i];
    Station station;
    auto stamp = FiniteNumber(s, "stamp", where);
    if (!stamp) return Error{stamp.error()};
    station.stamp = *stamp;
    for (auto [key, target] : {std::pair{"odom_T_head", &station.odom_T_head},
                               std::pair{"world_T_device", &station.world_T_device},
                               std::pair{"head_T_foot", &station.head_T_foot}}) {
      if (!s.contains(key)) return Error{FieldPath(where, key) + ": missing"};
      auto pose = PoseFromJson(s[key], FieldPath(where, key));
      if (!pose) return Error{pose.error()};
      *target = *pose;
    }
    if (s.contains("floor") && !s["floor"].is_null()) {
      auto floor = FloorFromJson(s["floor"], FieldPath(where, "floor"));
      if (!floor) return Error{floor.error()};
      station.floor = *floor;
    }
    log.stations.push_back(station);
  }
  if (j.contains("transitions") && !j["transitions"].is_null()) {
    const json& transitions = j["transitions"];
    if (!transitions.is_array()) return Error{"transitions: not an array"};
    for (std::size_t i = 0; i < transitions.size(); ++i) {
      const std::string where = "transitions[" + std::to_string(i) + "]";
      auto from = Index(transitions[i], "from", where);
      if (!from) return Error{from.error()};
      auto to = Index(transitions[i], "to", where);
      if (!to) return Error{to.error()};
      if (*from >= log.stations.size() || *to >= log.stations.size()) {
        return Error{where + ": station index out of range (there are " +
                     std::to_string(log.stations.size()) + " stations)"};
      }
      if (*from == *to) return Error{where + ": from and to are the same station"};
      Transition transition{*from, *to, calibration::TransitionKind::kAny};
      if (transitions[i].contains("kind")) {
        auto kind_name = String(transitions[i], "kind", where);
        if (!kind_name) return Error{kind_name.error()};
        auto kind = calibration::TransitionKindFromName(*kind_name);
        if (!kind) {
          return Error{where + ".kind: unknown kind \"" + *kind_name +
                       "\" (rotation, translation or any)"};
        }
        transition.kind = *kind;
      }
      log.transitions.push_back(transition);
    }
  } else {
    for (std::size_t i = 1; i < log.stations.size(); ++i) {
      log.transitions.push_back({i - 1, i, calibration::TransitionKind::kAny});
    }
  }
  // Optional: the encoders' lag the head moves measured (the calibration file's form).
  auto lag = EncoderLagFromCalibrationJson(j);
  if (!lag) return Error{lag.error()};
  if (*lag) log.encoder_lag = calibration::EncoderLagMeasurement{(*lag)->lag_s, (*lag)->sigma_s, 0};
  return log;
}

json CalibrationLogToJson(const CalibrationLog& log) {
  json stations = json::array();
  for (const Station& s : log.stations) {
    json station = {{"stamp", s.stamp},
                    {"odom_T_head", PoseToJson(s.odom_T_head)},
                    {"world_T_device", PoseToJson(s.world_T_device)},
                    {"head_T_foot", PoseToJson(s.head_T_foot)}};
    if (s.floor) {
      station["floor"] = {{"height", s.floor->height_m},
                          {"normal_in_device", VectorToJson(s.floor->normal_in_device)}};
    }
    stations.push_back(station);
  }
  json transitions = json::array();
  for (const Transition& t : log.transitions) {
    transitions.push_back(
        {{"from", t.from}, {"to", t.to}, {"kind", calibration::TransitionKindName(t.kind)}});
  }
  json out = {
      {"format", kCalibrationLogFormat}, {"stations", stations}, {"transitions", transitions}};
  if (log.encoder_lag) {
    out["encoder_lag"] = {{"lag_s", log.encoder_lag->lag_s},
                          {"sigma_s", log.encoder_lag->sigma_s},
                          {"windows", log.encoder_lag->windows}};
  }
  return out;
}

}  // namespace holonav::io
