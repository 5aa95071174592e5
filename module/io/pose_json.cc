#include "io/pose_json.h"

#include <cmath>

#include "geometry/rigid_transform.h"
#include "io/json_fields.h"

namespace holonav::io {

Result<Eigen::Isometry3d> PoseFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) return Error{where + ": not a Pose object"};
  const std::string position_path = FieldPath(where, "position");
  const std::string orientation_path = FieldPath(where, "orientation");
  if (!j.contains("position")) return Error{position_path + ": missing"};
  if (!j.contains("orientation")) return Error{orientation_path + ": missing"};
  const json& p = j["position"];
  const json& o = j["orientation"];
  double position[3];
  const char* kAxes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    auto value = FiniteNumber(p, kAxes[i], position_path);
    if (!value) return Error{value.error()};
    position[i] = *value;
  }
  double quaternion[4];  // x, y, z, w
  const char* kComponents[] = {"x", "y", "z", "w"};
  for (int i = 0; i < 4; ++i) {
    auto value = FiniteNumber(o, kComponents[i], orientation_path);
    if (!value) return Error{value.error()};
    quaternion[i] = *value;
  }
  const Eigen::Quaterniond q(quaternion[3], quaternion[0], quaternion[1], quaternion[2]);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    return Error{orientation_path + ": quaternion norm " + std::to_string(norm) +
                 " is not 1 (tolerance 1e-3)"};
  }
  return geometry::MakeTransform(Eigen::Vector3d(position[0], position[1], position[2]),
                                 q.normalized());
}

nlohmann::json PoseToJson(const Eigen::Isometry3d& a_T_b) {
  const Eigen::Quaterniond q = geometry::RotationOf(a_T_b);
  const Eigen::Vector3d t = a_T_b.translation();
  return {{"position", {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}}},
          {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

nlohmann::json VectorToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Result<Eigen::Vector3d> VectorFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) return Error{where + ": expected an array of 3 numbers"};
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) {
      return Error{where + "[" + std::to_string(i) + "]: not a finite number"};
    }
    v[i] = j[i].get<double>();
  }
  return v;
}

}  // namespace holonav::io
