#pragma once
// Top-down orthographic rendering of a triangle mesh (world frame, z up): the part of the mesh
// whose height above the floor plane lies in [low, high] is clipped to that band (Sutherland-
// Hodgman) and rasterised onto the floor at a resolution (OpenCV; filled polygons plus their
// outlines, since vertical walls project to lines). Shared by alignment and map capture.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "geometry/triangle_mesh.h"

namespace holonav::nav {

struct Raster {
  cv::Mat image;                                     ///< CV_8UC1, 255 where the band was drawn
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< world x, y of pixel (0, 0)'s corner
  double resolution = 0.05;                          ///< metres per pixel
  /// World coordinates of a pixel's centre (column u, row v; row 0 at the lowest y).
  Eigen::Vector2d Centre(int u, int v) const {
    return origin + resolution * Eigen::Vector2d(u + 0.5, v + 0.5);
  }
};

struct RenderRegion {
  Eigen::Vector2d origin;  ///< world x, y of the raster's corner
  int width = 0, height = 0;
};

/// The region covering every vertex of the mesh, with a one-pixel margin; empty for an empty
/// mesh or one larger than 64 Mpixel at this resolution.
std::optional<RenderRegion> MeshRegion(const geometry::TriangleMesh& mesh, double resolution);

/// The band's clipped polygons projected onto the floor (world x, y), with the same filter.
std::vector<std::vector<Eigen::Vector2d>> BandPolygons(
    const geometry::TriangleMesh& mesh, const Eigen::Vector4d& floor_plane, double low, double high,
    double local_radius = 0.0, const Eigen::Vector2d& local_centre = Eigen::Vector2d::Zero());

/// Renders the band. Triangles whose centroid is farther than `local_radius` (> 0) from
/// `local_centre` (world x, y) are skipped.
Raster RenderBand(const geometry::TriangleMesh& mesh, const Eigen::Vector4d& floor_plane,
                  double low, double high, double resolution, const RenderRegion& region,
                  double local_radius = 0.0,
                  const Eigen::Vector2d& local_centre = Eigen::Vector2d::Zero());

}  // namespace holonav::nav
