#pragma once
// A triangle mesh (shape_msgs/Mesh): vertices in some frame (named by the owner), triangles
// as vertex index triples.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace holonav::geometry {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

}  // namespace holonav::geometry
