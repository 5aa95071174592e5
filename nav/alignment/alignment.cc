#include "alignment/alignment.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "alignment/render.h"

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
  if (!std::isfinite(wall_top_m)) return Status::Failure("alignment wall_top_m must be finite");
  if (!(scale_prior_sigma >= 0 && scale_prior_sigma < 0.5))
    return Status::Failure("alignment scale_prior_sigma must be in [0, 0.5)");
  if (!(distinct_sigmas >= 0 && distinct_m > 0 && distinct_rad > 0 && correlation_length_m > 0))
    return Status::Failure("alignment distinctness options must be > 0");
  return Status::Ok();
}

namespace {

double Millis(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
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
  // Points on the projected outlines (a wall projects to a line: sampling it keeps the points
  // on the wall, where a raster would shift them by up to a pixel), plus the raster's interior
  // for horizontal surfaces in the band; then one point per pixel, the mean of its samples.
  const auto region = MeshRegion(mesh, resolution);
  if (!region) return {};
  struct Cellsum {
    Vector2d sum = Vector2d::Zero();
    int n = 0;
  };
  std::vector<Cellsum> cells(static_cast<std::size_t>(region->width) * region->height);
  auto add = [&](const Vector2d& p) {
    const Vector2d u = (p - region->origin) / resolution;
    const int i = static_cast<int>(std::floor(u.x())), j = static_cast<int>(std::floor(u.y()));
    if (i < 0 || j < 0 || i >= region->width || j >= region->height) return;
    Cellsum& c = cells[static_cast<std::size_t>(j) * region->width + i];
    c.sum += p;
    ++c.n;
  };
  for (const auto& polygon :
       BandPolygons(mesh, floor_plane, options.band_low_m, options.band_high_m,
                    options.local_radius_m, options.local_centre_in_world)) {
    for (std::size_t k = 0; k < polygon.size(); ++k) {
      const Vector2d& a = polygon[k];
      const Vector2d& b = polygon[(k + 1) % polygon.size()];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * resolution))));
      for (int s = 0; s < n; ++s) add(a + (b - a) * (static_cast<double>(s) / n));
    }
  }
  const Raster raster =
      RenderBand(mesh, floor_plane, options.band_low_m, options.band_high_m, resolution, *region,
                 options.local_radius_m, options.local_centre_in_world);
  // Walls by height: where the mesh also stands above wall_top_m, within a pixel.
  cv::Mat tall;
  const bool by_height =
      options.wall_top_m > options.band_low_m && options.wall_top_m < options.band_high_m;
  if (by_height) {
    const Raster top =
        RenderBand(mesh, floor_plane, options.wall_top_m, options.band_high_m, resolution, *region,
                   options.local_radius_m, options.local_centre_in_world);
    cv::dilate(top.image, tall, cv::Mat::ones(3, 3, CV_8UC1));
  }
  std::vector<Vector2d> points;
  for (int j = 0; j < region->height; ++j) {
    for (int i = 0; i < region->width; ++i) {
      if (by_height && !tall.at<std::uint8_t>(j, i)) continue;
      const Cellsum& c = cells[static_cast<std::size_t>(j) * region->width + i];
      if (c.n > 0) {
        points.push_back(c.sum / c.n);
      } else if (raster.image.at<std::uint8_t>(j, i)) {
        // Interior of a horizontal surface: the pixel's centre, unless an outline is next to it.
        bool outline_near = false;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) {
            const int ii = i + di, jj = j + dj;
            if (ii >= 0 && jj >= 0 && ii < region->width && jj < region->height) {
              outline_near |= cells[static_cast<std::size_t>(jj) * region->width + ii].n > 0;
            }
          }
        }
        if (!outline_near) points.push_back(raster.Centre(i, j));
      }
    }
  }
  return points;
}

ChamferField::ChamferField(const OccupancyGrid& map) : map_(map) {
  // The walls are the boundary of the free space: the cell edges between a free and a non-free
  // cell. They are represented on the lattice of cell corners, (width + 1) x (height + 1): a
  // corner is on the boundary when it touches both a free and a non-free cell. Distances on the
  // corner lattice, interpolated bilinearly, are then 0 along a wall edge and half a cell at the
  // centre of the cell next to it.
  auto is_free = [&](int x, int y) { return map.Contains({x, y}) && map.At({x, y}) == kFree; };
  const int w = map.width + 1, h = map.height + 1;
  cv::Mat not_boundary(h, w, CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int free = 0;
      for (int dy = -1; dy <= 0; ++dy) {
        for (int dx = -1; dx <= 0; ++dx) free += is_free(x + dx, y + dy);
      }
      if (free > 0 && free < 4) not_boundary.at<std::uint8_t>(y, x) = 0;
    }
  }
  cv::Mat distance;
  cv::distanceTransform(not_boundary, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  corners_width_ = w;
  corners_height_ = h;
  distance_.resize(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      distance_[static_cast<std::size_t>(y) * w + x] =
          static_cast<float>(distance.at<float>(y, x) * map.resolution);
    }
  }
}

double ChamferField::Distance(double x, double y, Vector2d* gradient) const {
  const double c = std::cos(map_.origin.z()), s = std::sin(map_.origin.z());
  const double dx = x - map_.origin.x(), dy = y - map_.origin.y();
  const double u = (c * dx + s * dy) / map_.resolution;  // corner-lattice coordinates
  const double v = (-s * dx + c * dy) / map_.resolution;
  const double far = 10.0;
  if (!(u >= 0.0 && v >= 0.0 && u < corners_width_ - 1 && v < corners_height_ - 1)) {
    if (gradient) gradient->setZero();
    return far;
  }
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const double fu = u - i, fv = v - j;
  const std::size_t w = static_cast<std::size_t>(corners_width_);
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
  if (o.pivot_in_world) {
    // Search in a frame w' parallel to the world with its origin at the pivot c:
    // map_T_w' = map_T_world * T(c), then map_T_world = map_T_w' * T(-c).
    const Vector2d c = *o.pivot_in_world;
    std::vector<Vector2d> shifted;
    shifted.reserve(world_points.size());
    for (const Vector2d& p : world_points) shifted.push_back(p - c);
    AlignmentOptions about_origin = o;
    about_origin.pivot_in_world.reset();
    Vector3d guess_about = guess;
    guess_about.head<2>() += Eigen::Rotation2Dd(guess.z()) * c;
    AlignmentResult r = AlignPoints(shifted, field, guess_about, about_origin);
    const Vector2d t = Vector2d(r.x, r.y) - Eigen::Rotation2Dd(r.yaw) * c;
    r.x = t.x();
    r.y = t.y();
    r.runner_up.head<2>() -= Eigen::Rotation2Dd(r.runner_up.z()) * c;
    r.map_T_world.translation().head<2>() = t;
    return r;
  }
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
  std::vector<std::pair<double, Vector3d>> refined;  ///< (coarse score, pose) per seed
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
      if (level == 2) refined.push_back({centre_score, seed});
      if (centre_score < best_score && level == 2) {
        best_score = centre_score;
        best = seed;
      }
    }
  }
  // Gauss-Newton on the points near a wall: q = (1 + s) R p + t, the scale s a nuisance about
  // the origin (the pivot) with a prior of scale_prior_sigma (a map drawn at a slightly wrong
  // scale, or SLAM's scale error: at the pivot it changes nothing; elsewhere it would pull the
  // pose). Whitened by an assumed point sigma of inlier_distance_m / 3.
  Vector3d pose = best;
  double scale = 0.0;
  Eigen::Matrix4d JtJ = Eigen::Matrix4d::Zero();
  double sigma2 = 0.0;
  std::size_t used = 0;
  const double point_sigma = o.inlier_distance_m / 3.0;
  const double scale_weight =
      o.scale_prior_sigma > 0.0 ? std::pow(point_sigma / o.scale_prior_sigma, 2) : 0.0;
  for (int iteration = 0; iteration < 15; ++iteration) {
    const Eigen::Matrix2d R = Rot(pose.z());
    Eigen::Matrix2d dR;
    dR << -std::sin(pose.z()), -std::cos(pose.z()), std::cos(pose.z()), -std::sin(pose.z());
    JtJ.setZero();
    Eigen::Vector4d Jtr = Eigen::Vector4d::Zero();
    double sum_r2 = 0.0;
    used = 0;
    for (const Vector2d& p : points) {
      const Vector2d q = (1.0 + scale) * (R * p) + pose.head<2>();
      Vector2d g;
      const double r = field.Distance(q.x(), q.y(), &g);
      if (r > 2.0 * o.inlier_distance_m) continue;
      Eigen::RowVector4d J;
      J << g.x(), g.y(), (1.0 + scale) * g.dot(dR * p), g.dot(R * p);
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * r;
      sum_r2 += r * r;
      ++used;
    }
    if (used < 10) break;
    sigma2 = sum_r2 / std::max<std::size_t>(1, used - 4);
    Eigen::Matrix4d H = JtJ + 1e-9 * Eigen::Matrix4d::Identity();
    if (o.scale_prior_sigma > 0.0) {
      H(3, 3) += scale_weight;
      Jtr(3) += scale_weight * scale;
    } else {
      H(3, 3) += 1e12;  // no scale
    }
    const Eigen::Vector4d delta = -H.ldlt().solve(Jtr);
    pose += delta.head<3>();
    scale += delta(3);
    if (delta.head<2>().norm() < 1e-5 && std::abs(delta.z()) < 1e-6 && std::abs(delta(3)) < 1e-7)
      break;
  }
  if (o.scale_prior_sigma > 0.0) JtJ(3, 3) += scale_weight;
  // Quality, with the fitted scale (what was matched).
  const Eigen::Matrix2d R = (1.0 + scale) * Rot(pose.z());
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
  result.scale_error = 1.0 / (1.0 + scale) - 1.0;  // the fit maps the mesh onto the map
  if (used >= 10) {
    if (o.scale_prior_sigma <= 0.0) JtJ(3, 3) = 1e12;
    const Eigen::Matrix4d covariance = sigma2 * JtJ.inverse();
    result.stddev = covariance.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
  }
  // Distinctness: the best refined candidate that is distinct from the result (else the best
  // distinct coarse one), compared point by point on truncated distances.
  auto distinct = [&](const Vector3d& other) {
    return (other.head<2>() - pose.head<2>()).norm() > o.distinct_m ||
           std::abs(std::remainder(other.z() - pose.z(), 2.0 * M_PI)) > o.distinct_rad;
  };
  std::optional<Vector3d> runner_up;
  double runner_up_score = INFINITY;
  for (const auto& [score, candidate] : refined) {
    if (distinct(candidate) && score < runner_up_score) {
      runner_up_score = score;
      runner_up = candidate;
    }
  }
  if (!runner_up) {
    for (const auto& [score, candidate] : candidates) {
      if (distinct(candidate)) {
        runner_up = candidate;
        break;
      }
    }
  }
  if (runner_up) {
    const Eigen::Matrix2d R2 = (1.0 + scale) * Rot(runner_up->z());
    double sum = 0.0;
    for (const Vector2d& p : points) {
      const Vector2d q1 = R * p + pose.head<2>();
      const Vector2d q2 = R2 * p + runner_up->head<2>();
      const double d = std::min(field.Distance(q2.x(), q2.y()), o.truncation_m) -
                       std::min(field.Distance(q1.x(), q1.y()), o.truncation_m);
      sum += d;
    }
    const double n = static_cast<double>(points.size());
    const double mean = sum / n;
    // Two equally good matches differ point by point only by the matched points' noise (their
    // RMS, at least a centimetre): sqrt(2) of it per point, one independent sample per
    // correlation length of wall (the rendered points are one per pixel of wall).
    const double n_eff =
        std::max(1.0, static_cast<double>(world_points.size()) * res / o.correlation_length_m);
    const double noise =
        std::max(std::isfinite(result.residual_rms_m) ? result.residual_rms_m : 0.0, 0.01);
    result.distinctness = mean / (noise * std::sqrt(2.0 / n_eff));
    result.runner_up = *runner_up;
    result.runner_up.z() = std::remainder(result.runner_up.z(), 2.0 * M_PI);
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
  if (runner_up && !(result.distinctness >= o.distinct_sigmas)) {
    why.precision(1);
    why << "ambiguous: another match " << (runner_up->head<2>() - pose.head<2>()).norm()
        << " m and "
        << std::abs(std::remainder(runner_up->z() - pose.z(), 2.0 * M_PI)) * 180.0 / M_PI
        << " degrees away fits almost as well (" << result.distinctness << " sigma, "
        << o.distinct_sigmas << " needed); scan a part of the room with more features";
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
