#pragma once
// shape_msgs/Mesh and shape_msgs/Plane as JSON (as they arrive over rosbridge):
//   Mesh:  {"vertices": [{"x", "y", "z"}, ...], "triangles": [{"vertex_indices": [i, j, k]}, ...]}
//   Plane: {"coef": [a, b, c, d]}   (a x + b y + c z + d = 0)

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/result.h"
#include "geometry/triangle_mesh.h"

namespace holonav::io {

nlohmann::json MeshToJson(const geometry::TriangleMesh& mesh);
/// Validates finiteness and index ranges.
Result<geometry::TriangleMesh> MeshFromJson(const nlohmann::json& j);

nlohmann::json PlaneToJson(const Eigen::Vector4d& coef);
/// The normal (a, b, c) must be non-zero; the result is scaled to a unit normal.
Result<Eigen::Vector4d> PlaneFromJson(const nlohmann::json& j);

}  // namespace holonav::io
