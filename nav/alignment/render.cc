#include "alignment/render.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace holonav::nav {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

/// Sutherland-Hodgman: keeps the part of `polygon` where height(p) is on the kept side of `limit`.
std::vector<Vector3d> ClipByHeight(const std::vector<Vector3d>& polygon,
                                   const Eigen::Vector4d& plane, double limit, bool keep_above) {
  std::vector<Vector3d> out;
  auto height = [&](const Vector3d& p) { return plane.head<3>().dot(p) + plane[3]; };
  auto inside = [&](const Vector3d& p) {
    return keep_above ? height(p) >= limit : height(p) <= limit;
  };
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vector3d& a = polygon[i];
    const Vector3d& b = polygon[(i + 1) % polygon.size()];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double ha = height(a), hb = height(b);
      out.push_back(a + (b - a) * ((limit - ha) / (hb - ha)));
    }
  }
  return out;
}

}  // namespace

std::optional<RenderRegion> MeshRegion(const geometry::TriangleMesh& mesh, double resolution) {
  if (mesh.vertices.empty() || !(resolution > 0.0)) return std::nullopt;
  Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v.head<2>());
    hi = hi.cwiseMax(v.head<2>());
  }
  RenderRegion region;
  region.origin = lo - Vector2d::Constant(resolution);
  region.width = static_cast<int>(std::ceil((hi.x() - lo.x()) / resolution)) + 3;
  region.height = static_cast<int>(std::ceil((hi.y() - lo.y()) / resolution)) + 3;
  if (static_cast<long long>(region.width) * region.height > 64LL * 1024 * 1024)
    return std::nullopt;
  return region;
}

std::vector<std::vector<Vector2d>> BandPolygons(const geometry::TriangleMesh& mesh,
                                                const Eigen::Vector4d& floor_plane, double low,
                                                double high, double local_radius,
                                                const Vector2d& local_centre) {
  std::vector<std::vector<Vector2d>> out;
  const double r2 = local_radius * local_radius;
  for (const auto& t : mesh.triangles) {
    std::vector<Vector3d> polygon = {mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]};
    if (local_radius > 0.0) {
      const Vector2d centroid = (polygon[0] + polygon[1] + polygon[2]).head<2>() / 3.0;
      if ((centroid - local_centre).squaredNorm() > r2) continue;
    }
    polygon = ClipByHeight(polygon, floor_plane, low, true);
    if (polygon.size() < 2) continue;
    polygon = ClipByHeight(polygon, floor_plane, high, false);
    if (polygon.size() < 2) continue;
    std::vector<Vector2d> projected;
    for (const Vector3d& p : polygon) projected.push_back(p.head<2>());
    out.push_back(std::move(projected));
  }
  return out;
}

Raster RenderBand(const geometry::TriangleMesh& mesh, const Eigen::Vector4d& floor_plane,
                  double low, double high, double resolution, const RenderRegion& region,
                  double local_radius, const Vector2d& local_centre) {
  Raster raster;
  raster.origin = region.origin;
  raster.resolution = resolution;
  raster.image = cv::Mat::zeros(region.height, region.width, CV_8UC1);
  for (const auto& polygon :
       BandPolygons(mesh, floor_plane, low, high, local_radius, local_centre)) {
    std::vector<cv::Point> pixels;
    for (const Vector2d& p : polygon) {
      const Vector2d u = (p - region.origin) / resolution;
      pixels.emplace_back(static_cast<int>(std::floor(u.x())), static_cast<int>(std::floor(u.y())));
    }
    cv::fillConvexPoly(raster.image, pixels, 255);
    cv::polylines(raster.image, pixels, true, 255, 1);  // vertical walls project to lines
  }
  return raster;
}

}  // namespace holonav::nav
