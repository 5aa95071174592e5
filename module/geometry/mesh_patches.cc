#include "geometry/mesh_patches.h"

#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace holonav::geometry {

namespace {

std::int64_t Key(long long x, long long y, long long z) {
  // 21 bits a coordinate (+-1 M cells: +-262 km at 0.25 m), packed into one integer.
  const std::int64_t m = (1 << 21) - 1;
  return ((x & m) << 42) | ((y & m) << 21) | (z & m);
}

Eigen::Vector3d Centroid(const TriangleMesh& mesh, const std::array<std::uint32_t, 3>& t) {
  return (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
}

}  // namespace

void MergeMeshPatch(TriangleMesh* accumulated, const TriangleMesh& patch, double cell_m) {
  std::unordered_set<std::int64_t> covered;
  auto cell = [cell_m](double v) { return static_cast<long long>(std::floor(v / cell_m)); };
  for (const auto& t : patch.triangles) {
    const Eigen::Vector3d c = Centroid(patch, t);
    const long long x = cell(c.x()), y = cell(c.y());
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) covered.insert(Key(x + dx, y + dy, 0));
  }
  TriangleMesh merged;
  std::vector<std::int64_t> remap(accumulated->vertices.size(), -1);
  for (const auto& t : accumulated->triangles) {
    const Eigen::Vector3d c = Centroid(*accumulated, t);
    if (covered.count(Key(cell(c.x()), cell(c.y()), 0))) continue;
    std::array<std::uint32_t, 3> kept{};
    for (int k = 0; k < 3; ++k) {
      if (remap[t[k]] < 0) {
        remap[t[k]] = static_cast<std::int64_t>(merged.vertices.size());
        merged.vertices.push_back(accumulated->vertices[t[k]]);
      }
      kept[k] = static_cast<std::uint32_t>(remap[t[k]]);
    }
    merged.triangles.push_back(kept);
  }
  const auto offset = static_cast<std::uint32_t>(merged.vertices.size());
  merged.vertices.insert(merged.vertices.end(), patch.vertices.begin(), patch.vertices.end());
  for (const auto& t : patch.triangles)
    merged.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  *accumulated = std::move(merged);
}

}  // namespace holonav::geometry
