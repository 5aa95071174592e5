#include "alignment/alignment.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace holonav::nav {

using Eigen::Vector2d;
using Eigen::Vector3d;

Status AlignmentOptions::Validate() const {
  if (!(band_high_m > band_low_m))
    return Status::Failure("alignment band_high_m must be above band_low_m");
  if (!(search_radius_m >= 0 && search_yaw_rad >= 0))
    return Status::Failure("alignment search window must be >= 0");
  if (!(inlier_distance_m > 0 && truncation_m > inlier_distance_m)) {
    return Status::Failure("alignment truncation_m must exceed inlier_distance_m > 0");
  }
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1))
    return Status::Failure("alignment min_inlier_ratio in [0, 1]");
  if (coarse_points < 10 || max_points < coarse_points)
    return Status::Failure("alignment point counts too small");
  return Status::Ok();
}

namespace {

double Millis(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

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

Eigen::Matrix2d Rot(double yaw) {
  Eigen::Matrix2d R;
  R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return R;
}

std::vector<Vector2d> Subsample(const std::vector<Vector2d>& points, std::size_t n) {
  if (points.size() <= n) return points;
  std::vector<Vector2d> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(points[i * points.size() / n]);
  return out;
}

double Score(const std::vector<Vector2d>& points, const ChamferField& field, const Vector3d& pose,
             double truncation) {
  const Eigen::Matrix2d R = Rot(pose.z());
  double sum = 0.0;
  for (const Vector2d& p : points) {
    const Vector2d q = R * p + pose.head<2>();
    sum += std::min(field.Distance(q.x(), q.y()), truncation);
  }
  return sum / points.size();
}

}  // namespace

std::vector<Vector2d> RenderWallPoints(const geometry::TriangleMesh& mesh,
                                       const Eigen::Vector4d& floor_plane, double resolution,
                                       const AlignmentOptions& options) {
  // Clip every triangle to the height band; keep the projected polygons.
  std::vector<std::vector<Vector2d>> polygons;
  Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  const double r2 = options.local_radius_m * options.local_radius_m;
  for (const auto& t : mesh.triangles) {
    std::vector<Vector3d> polygon = {mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]};
    if (options.local_radius_m > 0.0) {
      const Vector2d centroid = (polygon[0] + polygon[1] + polygon[2]).head<2>() / 3.0;
      if ((centroid - options.local_centre_in_world).squaredNorm() > r2) continue;
    }
    polygon = ClipByHeight(polygon, floor_plane, options.band_low_m, true);
    if (polygon.size() < 2) continue;
    polygon = ClipByHeight(polygon, floor_plane, options.band_high_m, false);
    if (polygon.size() < 2) continue;
    std::vector<Vector2d> projected;
    for (const Vector3d& p : polygon) {
      projected.push_back(p.head<2>());
      lo = lo.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    }
    polygons.push_back(std::move(projected));
  }
  if (polygons.empty()) return {};
  const int width = static_cast<int>(std::ceil((hi.x() - lo.x()) / resolution)) + 3;
  const int height = static_cast<int>(std::ceil((hi.y() - lo.y()) / resolution)) + 3;
  if (static_cast<long long>(width) * height > 64LL * 1024 * 1024)
    return {};  // > 64 Mpixel: refuse
  cv::Mat image = cv::Mat::zeros(height, width, CV_8UC1);
  const Vector2d origin = lo - Vector2d::Constant(resolution);
  for (const auto& polygon : polygons) {
    std::vector<cv::Point> pixels;
    for (const Vector2d& p : polygon) {
      const Vector2d u = (p - origin) / resolution;
      pixels.emplace_back(static_cast<int>(std::floor(u.x())), static_cast<int>(std::floor(u.y())));
    }
    cv::fillConvexPoly(image, pixels, 255);
    cv::polylines(image, pixels, true, 255, 1);  // vertical walls project to lines
  }
  std::vector<cv::Point> on;
  cv::findNonZero(image, on);
  std::vector<Vector2d> points;
  points.reserve(on.size());
  for (const cv::Point& p : on)
    points.push_back(origin + resolution * Vector2d(p.x + 0.5, p.y + 0.5));
  return points;
}

ChamferField::ChamferField(const OccupancyGrid& map) : map_(map) {
  // Walls: non-free cells next to a free cell (the free space's boundary).
  cv::Mat not_wall(map.height, map.width, CV_8UC1, cv::Scalar(255));
  auto is_free = [&](int x, int y) { return map.Contains({x, y}) && map.At({x, y}) == kFree; };
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      if (is_free(x, y)) continue;
      if (is_free(x + 1, y) || is_free(x - 1, y) || is_free(x, y + 1) || is_free(x, y - 1)) {
        not_wall.at<std::uint8_t>(y, x) = 0;
      }
    }
  }
  cv::Mat distance;
  cv::distanceTransform(not_wall, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  distance_.resize(static_cast<std::size_t>(map.width) * map.height);
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      // The wall surface is the cell's edge, half a cell from its centre.
      const float d = distance.at<float>(y, x);
      distance_[static_cast<std::size_t>(y) * map.width + x] =
          static_cast<float>(std::max(0.0, (d - 0.5) * map.resolution));
    }
  }
}

double ChamferField::Distance(double x, double y, Vector2d* gradient) const {
  const double c = std::cos(map_.origin.z()), s = std::sin(map_.origin.z());
  const double dx = x - map_.origin.x(), dy = y - map_.origin.y();
  const double u = (c * dx + s * dy) / map_.resolution - 0.5;  // cell-centre coordinates
  const double v = (-s * dx + c * dy) / map_.resolution - 0.5;
  const double far = 10.0;
  if (!(u >= 0.0 && v >= 0.0 && u < map_.width - 1 && v < map_.height - 1)) {
    if (gradient) gradient->setZero();
    return far;
  }
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const double fu = u - i, fv = v - j;
  const std::size_t w = static_cast<std::size_t>(map_.width);
  const double d00 = distance_[j * w + i], d10 = distance_[j * w + i + 1];
  const double d01 = distance_[(j + 1) * w + i], d11 = distance_[(j + 1) * w + i + 1];
  if (gradient) {
    const double gu = ((1 - fv) * (d10 - d00) + fv * (d11 - d01)) / map_.resolution;
    const double gv = ((1 - fu) * (d01 - d00) + fu * (d11 - d10)) / map_.resolution;
    *gradient = Vector2d(c * gu - s * gv, s * gu + c * gv);  // back into the map frame
  }
  return (1 - fv) * ((1 - fu) * d00 + fu * d10) + fv * ((1 - fu) * d01 + fu * d11);
}

AlignmentResult AlignPoints(const std::vector<Vector2d>& world_points, const ChamferField& field,
                            const Vector3d& guess, const AlignmentOptions& o) {
  const auto begin = std::chrono::steady_clock::now();
  AlignmentResult result;
  auto refuse = [&](const std::string& reason) {
    result.accepted = false;
    result.reason = reason;
    result.time_ms = Millis(begin);
    return result;
  };
  if (world_points.size() < 50) {
    return refuse("the HoloLens mesh has too few walls between floor + " +
                  std::to_string(o.band_low_m) + " m and + " + std::to_string(o.band_high_m) +
                  " m (" + std::to_string(world_points.size()) + " points); scan more of the room");
  }
  const std::vector<Vector2d> points = Subsample(world_points, o.max_points);
  const std::vector<Vector2d> coarse = Subsample(world_points, o.coarse_points);
  result.points = points.size();
  // Coarse search on a grid of poses, then two finer levels around the best candidates.
  const double res = field.Map().resolution;
  double step_xy = std::max(0.2, 2.0 * res), step_yaw = 2.0 * M_PI / 180.0;
  std::vector<std::pair<double, Vector3d>> candidates;
  const int nxy = static_cast<int>(std::round(o.search_radius_m / step_xy));
  const int nyaw = static_cast<int>(std::round(o.search_yaw_rad / step_yaw));
  for (int k = -nyaw; k <= nyaw; ++k) {
    for (int i = -nxy; i <= nxy; ++i) {
      for (int j = -nxy; j <= nxy; ++j) {
        const Vector3d pose = guess + Vector3d(i * step_xy, j * step_xy, k * step_yaw);
        candidates.push_back({Score(coarse, field, pose, o.truncation_m), pose});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  // Keep the 8 best distinct candidates.
  std::vector<Vector3d> seeds;
  for (const auto& [score, pose] : candidates) {
    bool distinct = true;
    for (const Vector3d& s : seeds) {
      distinct &= (s.head<2>() - pose.head<2>()).norm() > 1.5 * step_xy ||
                  std::abs(s.z() - pose.z()) > 1.5 * step_yaw;
    }
    if (distinct) seeds.push_back(pose);
    if (seeds.size() == 8) break;
  }
  Vector3d best = seeds.front();
  double best_score = INFINITY;
  for (Vector3d seed : seeds) {
    double sxy = step_xy, syaw = step_yaw;
    for (int level = 0; level < 3; ++level) {
      sxy *= 0.5;
      syaw *= 0.5;
      Vector3d centre = seed;
      double centre_score = INFINITY;
      for (int k = -2; k <= 2; ++k) {
        for (int i = -2; i <= 2; ++i) {
          for (int j = -2; j <= 2; ++j) {
            const Vector3d pose = centre + Vector3d(i * sxy, j * sxy, k * syaw);
            const double score = Score(coarse, field, pose, o.truncation_m);
            if (score < centre_score) {
              centre_score = score;
              seed = pose;
            }
          }
        }
      }
      if (centre_score < best_score && level == 2) {
        best_score = centre_score;
        best = seed;
      }
    }
  }
  // Gauss-Newton on the points near a wall.
  Vector3d pose = best;
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  double sigma2 = 0.0;
  std::size_t used = 0;
  for (int iteration = 0; iteration < 15; ++iteration) {
    const Eigen::Matrix2d R = Rot(pose.z());
    Eigen::Matrix2d dR;
    dR << -std::sin(pose.z()), -std::cos(pose.z()), std::cos(pose.z()), -std::sin(pose.z());
    JtJ.setZero();
    Vector3d Jtr = Vector3d::Zero();
    double sum_r2 = 0.0;
    used = 0;
    for (const Vector2d& p : points) {
      const Vector2d q = R * p + pose.head<2>();
      Vector2d g;
      const double r = field.Distance(q.x(), q.y(), &g);
      if (r > 2.0 * o.inlier_distance_m) continue;
      Eigen::RowVector3d J;
      J << g.x(), g.y(), g.dot(dR * p);
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * r;
      sum_r2 += r * r;
      ++used;
    }
    if (used < 10) break;
    sigma2 = sum_r2 / std::max<std::size_t>(1, used - 3);
    const Vector3d delta = -(JtJ + 1e-9 * Eigen::Matrix3d::Identity()).ldlt().solve(Jtr);
    pose += delta;
    if (delta.head<2>().norm() < 1e-5 && std::abs(delta.z()) < 1e-6) break;
  }
  // Quality.
  const Eigen::Matrix2d R = Rot(pose.z());
  std::size_t inliers = 0;
  double inlier_r2 = 0.0;
  for (const Vector2d& p : points) {
    const Vector2d q = R * p + pose.head<2>();
    const double r = field.Distance(q.x(), q.y());
    if (r <= o.inlier_distance_m) {
      ++inliers;
      inlier_r2 += r * r;
    }
  }
  result.x = pose.x();
  result.y = pose.y();
  result.yaw = std::remainder(pose.z(), 2.0 * M_PI);
  result.inlier_ratio = static_cast<double>(inliers) / points.size();
  result.residual_rms_m = inliers ? std::sqrt(inlier_r2 / inliers) : INFINITY;
  if (used >= 10) {
    const Eigen::Matrix3d covariance = sigma2 * JtJ.inverse();
    result.stddev = covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  }
  result.map_T_world = Eigen::Isometry3d::Identity();
  result.map_T_world.linear() = Eigen::AngleAxisd(result.yaw, Vector3d::UnitZ()).toRotationMatrix();
  result.map_T_world.translation() = Vector3d(result.x, result.y, 0.0);
  result.time_ms = Millis(begin);
  std::ostringstream why;
  why.precision(0);
  why << std::fixed;
  if (result.inlier_ratio < o.min_inlier_ratio) {
    why << "only " << 100.0 * result.inlier_ratio
        << " % of the HoloLens walls match the floor map; move the guess closer or scan more of "
           "the room";
    return refuse(why.str());
  }
  if (result.residual_rms_m > o.max_residual_m) {
    why.precision(1);
    why << "the walls match only loosely (" << 100.0 * result.residual_rms_m
        << " cm RMS); scan the room again";
    return refuse(why.str());
  }
  const Vector3d correction = pose - guess;
  if (correction.head<2>().cwiseAbs().maxCoeff() > o.search_radius_m - 0.5 * step_xy ||
      std::abs(correction.z()) > o.search_yaw_rad - 0.5 * step_yaw) {
    return refuse("the best match lies at the edge of the search window (the guess is more than " +
                  std::to_string(o.search_radius_m).substr(0, 3) + " m or " +
                  std::to_string(static_cast<int>(o.search_yaw_rad * 180 / M_PI)) +
                  " degrees off); move the guess closer");
  }
  result.accepted = true;
  return result;
}

AlignmentResult Align(const geometry::TriangleMesh& mesh, const Eigen::Vector4d& floor_plane,
                      const ChamferField& field, const Vector3d& guess,
                      const AlignmentOptions& options) {
  const auto begin = std::chrono::steady_clock::now();
  const std::vector<Vector2d> points =
      RenderWallPoints(mesh, floor_plane, field.Map().resolution, options);
  AlignmentResult result = AlignPoints(points, field, guess, options);
  // The floor is at height 0 on the map: the world origin is d above it (unit normal up).
  result.map_T_world.translation().z() = floor_plane[3];
  result.time_ms = Millis(begin);
  return result;
}

}  // namespace holonav::nav
