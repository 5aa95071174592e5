#include "io/mesh_json.h"

#include "io/json_fields.h"

namespace holonav::io {

json MeshToJson(const geometry::TriangleMesh& mesh) {
  json vertices = json::array();
  for (const Eigen::Vector3d& v : mesh.vertices) {
    vertices.push_back({{"x", v.x()}, {"y", v.y()}, {"z", v.z()}});
  }
  json triangles = json::array();
  for (const auto& t : mesh.triangles) {
    triangles.push_back({{"vertex_indices", {t[0], t[1], t[2]}}});
  }
  return {{"vertices", vertices}, {"triangles", triangles}};
}

Result<geometry::TriangleMesh> MeshFromJson(const json& j) {
  if (!j.is_object()) return Error{"mesh: not a JSON object"};
  if (!j.contains("vertices") || !j["vertices"].is_array())
    return Error{"vertices: missing or not an array"};
  if (!j.contains("triangles") || !j["triangles"].is_array())
    return Error{"triangles: missing or not an array"};
  geometry::TriangleMesh mesh;
  const json& vertices = j["vertices"];
  mesh.vertices.reserve(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const std::string where = "vertices[" + std::to_string(i) + "]";
    Eigen::Vector3d v;
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      auto value = FiniteNumber(vertices[i], axes[k], where);
      if (!value) return Error{value.error()};
      v[k] = *value;
    }
    mesh.vertices.push_back(v);
  }
  const json& triangles = j["triangles"];
  mesh.triangles.reserve(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const std::string where = "triangles[" + std::to_string(i) + "].vertex_indices";
    if (!triangles[i].is_object() || !triangles[i].contains("vertex_indices")) {
      return Error{where + ": missing"};
    }
    const json& idx = triangles[i]["vertex_indices"];
    if (!idx.is_array() || idx.size() != 3) return Error{where + ": expected 3 indices"};
    std::array<std::uint32_t, 3> t;
    for (int k = 0; k < 3; ++k) {
      if (!idx[k].is_number_integer() || idx[k].get<long long>() < 0 ||
          idx[k].get<unsigned long long>() >= mesh.vertices.size()) {
        return Error{where + "[" + std::to_string(k) + "]: not a vertex index (there are " +
                     std::to_string(mesh.vertices.size()) + " vertices)"};
      }
      t[k] = idx[k].get<std::uint32_t>();
    }
    mesh.triangles.push_back(t);
  }
  return mesh;
}

json PlaneToJson(const Eigen::Vector4d& coef) {
  return {{"coef", {coef[0], coef[1], coef[2], coef[3]}}};
}

Result<Eigen::Vector4d> PlaneFromJson(const json& j) {
  if (!j.is_object() || !j.contains("coef")) return Error{"plane.coef: missing"};
  const json& c = j["coef"];
  if (!c.is_array() || c.size() != 4) return Error{"plane.coef: expected 4 numbers"};
  Eigen::Vector4d coef;
  for (int k = 0; k < 4; ++k) {
    if (!c[k].is_number() || !std::isfinite(c[k].get<double>())) {
      return Error{"plane.coef[" + std::to_string(k) + "]: not a finite number"};
    }
    coef[k] = c[k].get<double>();
  }
  const double n = coef.head<3>().norm();
  if (n < 1e-9) return Error{"plane.coef: the normal (a, b, c) is zero"};
  return Eigen::Vector4d(coef / n);
}

}  // namespace holonav::io
