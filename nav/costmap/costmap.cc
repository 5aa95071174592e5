#include "costmap/costmap.h"

#include <atomic>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace holonav::nav {

Status CostmapOptions::Validate() const {
  if (!(inscribed_radius_m >= 0.0 && std::isfinite(inscribed_radius_m))) {
    return Status::Failure("costmap inscribed_radius_m must be >= 0");
  }
  if (!(inflation_radius_m >= inscribed_radius_m && std::isfinite(inflation_radius_m))) {
    return Status::Failure("costmap inflation_radius_m must be >= inscribed_radius_m");
  }
  if (!(cost_scaling_factor > 0.0 && std::isfinite(cost_scaling_factor))) {
    return Status::Failure("costmap cost_scaling_factor must be > 0");
  }
  if (occupied_threshold < 1 || occupied_threshold > 100) {
    return Status::Failure("costmap occupied_threshold must be in [1, 100]");
  }
  return Status::Ok();
}

std::uint8_t InflationCost(double d, const CostmapOptions& o) {
  if (d <= 0.0) return kLethalCost;
  if (d <= o.inscribed_radius_m) return kInscribedCost;
  if (d > o.inflation_radius_m) return kFreeCost;
  const double cost = 252.0 * std::exp(-o.cost_scaling_factor * (d - o.inscribed_radius_m));
  return static_cast<std::uint8_t>(std::min(252.0, cost));
}

Costmap::Costmap(const OccupancyGrid& map, const CostmapOptions& options)
    : map_(map), options_(options), width_(map.width), height_(map.height) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  static_obstacle_.assign(n, 0);
  runtime_obstacle_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int8_t v = map_.data[i];
    static_obstacle_[i] =
        (v >= options_.occupied_threshold || (v == kUnknown && options_.unknown_is_obstacle)) ? 1
                                                                                              : 0;
  }
  Reinflate();
}

void Costmap::Reinflate() {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  // Distance transform: distance of every free cell to the nearest obstacle cell (in cells).
  cv::Mat free_mask(height_, width_, CV_8UC1);
  for (std::size_t i = 0; i < n; ++i) {
    free_mask.data[i] = (static_obstacle_[i] || runtime_obstacle_[i]) ? 0 : 255;
  }
  cv::Mat distance;
  cv::distanceTransform(free_mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cost_.assign(n, kFreeCost);
  distance_m_.assign(n, 0.0f);
  const float* d = distance.ptr<float>();
  for (std::size_t i = 0; i < n; ++i) {
    // Nav2 / costmap_2d: the distance between cell centres; obstacle cells have d = 0 (lethal).
    const double metres = d[i] * map_.resolution;
    distance_m_[i] = static_cast<float>(metres);
    cost_[i] = d[i] > 0.0f ? InflationCost(metres, options_) : kLethalCost;
    if (!options_.unknown_is_obstacle && map_.data[i] == kUnknown && cost_[i] < kInscribedCost) {
      cost_[i] = kUnknownCost;
    }
  }
  // Unique across all costmaps: a costmap assigned over another (same address) must not look
  // unchanged to a cache keyed on its revision.
  static std::atomic<std::uint64_t> last_revision{0};
  revision_ = ++last_revision;
}

std::uint8_t Costmap::CostAt(double x, double y) const {
  const auto cell = map_.CellAt(x, y);
  return cell ? Cost(*cell) : kLethalCost;
}

void Costmap::AddObstacleDisc(double x, double y, double radius_m) {
  const int r = static_cast<int>(std::ceil(radius_m / map_.resolution)) + 1;
  const auto centre = map_.CellAt(x, y);
  if (!centre) return;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const Cell c{centre->x + dx, centre->y + dy};
      if (!Contains(c)) continue;
      const Eigen::Vector2d p = map_.CellCenter(c);
      if (std::hypot(p.x() - x, p.y() - y) <= radius_m) runtime_obstacle_[Index(c)] = 1;
    }
  }
}

void Costmap::ClearObstacles() { std::fill(runtime_obstacle_.begin(), runtime_obstacle_.end(), 0); }

}  // namespace holonav::nav
