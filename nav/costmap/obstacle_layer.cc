#include "costmap/obstacle_layer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace holonav::nav {

Status ObstacleLayerOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(max_mark_range_m)) return Status::Failure("obstacles max_mark_range_m must be > 0");
  if (!(positive(max_clear_range_m) && max_clear_range_m >= max_mark_range_m))
    return Status::Failure("obstacles max_clear_range_m must be >= max_mark_range_m");
  if (!positive(decay_s)) return Status::Failure("obstacles decay_s must be > 0");
  if (!positive(surface_decay_s)) return Status::Failure("obstacles surface_decay_s must be > 0");
  if (!(std::isfinite(static_margin_m) && static_margin_m >= 0.0))
    return Status::Failure("obstacles static_margin_m must be >= 0");
  if (!(std::isfinite(mark_padding_m) && mark_padding_m >= 0.0 && mark_padding_m <= 1.0))
    return Status::Failure("obstacles mark_padding_m must be in [0, 1] m");
  if (!(std::isfinite(occluded_depth_m) && occluded_depth_m >= 0.0 && occluded_depth_m <= 2.0))
    return Status::Failure("obstacles occluded_depth_m must be in [0, 2] m");
  return Status::Ok();
}

namespace {

/// Map point -> continuous grid coordinates (cells; cell (i, j) spans [i, i + 1) x [j, j + 1)).
Eigen::Vector2d GridCoordinates(const OccupancyGrid& map, const Eigen::Vector2d& p) {
  const double c = std::cos(map.origin.z()), s = std::sin(map.origin.z());
  const Eigen::Vector2d d = p - map.origin.head<2>();
  return Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y()) / map.resolution;
}

/// Calls visit(x, y) for the cells of the line from cell a to cell b (Bresenham, both ends
/// included, a first), stopping early when visit returns false.
template <typename Visit>
void TraceLine(int ax, int ay, int bx, int by, Visit visit) {
  const int dx = std::abs(bx - ax), dy = -std::abs(by - ay);
  const int sx = ax < bx ? 1 : -1, sy = ay < by ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    if (!visit(ax, ay)) return;
    if (ax == bx && ay == by) return;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      ax += sx;
    }
    if (e2 <= dx) {
      err += dx;
      ay += sy;
    }
  }
}

}  // namespace

bool ObstacleLayer::IsMapWall(const Eigen::Vector2d& p) const {
  const OccupancyGrid& map = costmap_.Map();
  const auto cell = map.CellAt(p.x(), p.y());
  if (!cell) return false;
  const double half_diagonal = 0.5 * std::sqrt(2.0) * map.resolution;
  const double centres_m = costmap_.StaticObstacleDistance(*cell);
  if (centres_m <= options_.static_margin_m + half_diagonal) return true;
  // p is within half a diagonal of its cell's centre, an obstacle's square within half a
  // diagonal of its own: no square is within the margin of p.
  if (centres_m > options_.static_margin_m + 2.0 * half_diagonal) return false;
  // p in the grid's own axes (the map's origin may have a yaw), in cells from its corner.
  const double c = std::cos(map.origin.z()), s = std::sin(map.origin.z());
  const Eigen::Vector2d d = p - map.origin.head<2>();
  const Eigen::Vector2d in_cells =
      Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y()) / map.resolution;
  const int r = static_cast<int>(std::ceil(options_.static_margin_m / map.resolution)) + 1;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const Cell o{cell->x + dx, cell->y + dy};
      if (!costmap_.Contains(o) || costmap_.StaticObstacleDistance(o) > 0.0) continue;
      // From p to the square [o.x, o.x + 1] x [o.y, o.y + 1] (cells), in metres.
      const Eigen::Vector2d outside(std::max({o.x - in_cells.x(), 0.0, in_cells.x() - o.x - 1}),
                                    std::max({o.y - in_cells.y(), 0.0, in_cells.y() - o.y - 1}));
      if (outside.norm() * map.resolution <= options_.static_margin_m) return true;
    }
  }
  return false;
}

ObstacleLayer::ObstacleLayer(Costmap& costmap, const ObstacleLayerOptions& options)
    : costmap_(costmap), options_(options) {
  const std::size_t n = static_cast<std::size_t>(costmap.Width()) * costmap.Height();
  ray_seen_.assign(n, kNever);
  surface_seen_.assign(n, kNever);
  observed_.assign(n, kNever);
  touched_.assign(n, 0);
}

void ObstacleLayer::Touch(std::size_t index) {
  if (touched_[index]) return;
  touched_[index] = 1;
  touched_list_.push_back(static_cast<std::uint32_t>(index));
}

void ObstacleLayer::AddRays(const std::vector<ObstacleRay>& rays, double now_s) {
  const OccupancyGrid& map = costmap_.Map();
  const float t = static_cast<float>(now_s - Epoch(now_s));
  std::vector<std::size_t> marks;
  // Clear first, then mark: a cell one ray passes and another hits in the same frame is marked.
  for (const ObstacleRay& ray : rays) {
    if (!ray.origin.allFinite() || !ray.end.allFinite()) continue;
    const Eigen::Vector2d along = ray.end - ray.origin;
    const double length = along.norm();
    const double clear_length = std::min(length, options_.max_clear_range_m);
    const Eigen::Vector2d a = GridCoordinates(map, ray.origin);
    const int ax = static_cast<int>(std::floor(a.x())), ay = static_cast<int>(std::floor(a.y()));
    const bool ends_on_hit = ray.hit && clear_length == length;
    // Lines across the wedge, at most half a cell apart at its far end.
    const double width = std::isfinite(ray.width_rad) ? std::max(0.0, ray.width_rad) : 0.0;
    const int lines =
        width > 0.0 ? 1 + static_cast<int>(std::ceil(clear_length * width / (0.5 * map.resolution)))
                    : 1;
    const double heading = std::atan2(along.y(), along.x());
    for (int l = 0; l < lines && ray.clears && length > 0.0; ++l) {
      const double angle = lines == 1 ? heading : heading + width * (double(l) / (lines - 1) - 0.5);
      const Eigen::Vector2d to =
          ray.origin + clear_length * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const Eigen::Vector2d b = GridCoordinates(map, to);
      const int bx = static_cast<int>(std::floor(b.x())), by = static_cast<int>(std::floor(b.y()));
      TraceLine(ax, ay, bx, by, [&](int x, int y) {
        if (ends_on_hit && x == bx && y == by) return false;  // the hit cell is not cleared
        const Cell c{x, y};
        if (!costmap_.Contains(c)) return true;  // outside the map: nothing to clear there
        const std::size_t i = costmap_.Index(c);
        observed_[i] = t;
        if (ray_seen_[i] != kNever) {
          ray_seen_[i] = kNever;
          Touch(i);
        }
        return true;
      });
    }
    // Behind a hit: seen (the obstacle's body, or hidden by it), neither cleared nor marked.
    if (ray.hit && ends_on_hit && options_.occluded_depth_m > 0.0) {
      for (int l = 0; l < lines && length > 0.0; ++l) {
        const double angle =
            lines == 1 ? heading : heading + width * (double(l) / (lines - 1) - 0.5);
        const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
        const Eigen::Vector2d from = GridCoordinates(map, ray.origin + length * direction);
        const Eigen::Vector2d to =
            GridCoordinates(map, ray.origin + (length + options_.occluded_depth_m) * direction);
        TraceLine(static_cast<int>(std::floor(from.x())), static_cast<int>(std::floor(from.y())),
                  static_cast<int>(std::floor(to.x())), static_cast<int>(std::floor(to.y())),
                  [&](int x, int y) {
                    const Cell c{x, y};
                    if (costmap_.Contains(c)) observed_[costmap_.Index(c)] = t;
                    return true;
                  });
      }
    }
    if (ray.hit && length <= options_.max_mark_range_m) {
      const auto cell = map.CellAt(ray.end.x(), ray.end.y());
      if (cell && !IsMapWall(ray.end) &&
          costmap_.StaticData()[costmap_.Index(*cell)] != kLethalCost) {
        const int r = static_cast<int>(std::ceil(options_.mark_padding_m / map.resolution));
        for (int dy = -r; dy <= r; ++dy) {
          for (int dx = -r; dx <= r; ++dx) {
            const Cell c{cell->x + dx, cell->y + dy};
            if (!costmap_.Contains(c) ||
                (map.CellCenter(c) - ray.end).norm() > options_.mark_padding_m + 1e-9)
              continue;
            if (costmap_.StaticData()[costmap_.Index(c)] == kLethalCost) continue;
            marks.push_back(costmap_.Index(c));
          }
        }
        marks.push_back(costmap_.Index(*cell));
      }
    }
  }
  for (const std::size_t i : marks) {
    ray_seen_[i] = observed_[i] = t;
    Touch(i);
  }
}

void ObstacleLayer::MarkObserved(const std::vector<Cell>& cells, double now_s) {
  const float t = static_cast<float>(now_s - Epoch(now_s));
  for (const Cell& c : cells)
    if (costmap_.Contains(c)) observed_[costmap_.Index(c)] = t;
}

void ObstacleLayer::SetSurfaces(const std::vector<Eigen::Vector2d>& points,
                                const Eigen::Vector2d& centre, double radius_m, double now_s) {
  const OccupancyGrid& map = costmap_.Map();
  const float t = static_cast<float>(now_s - Epoch(now_s));
  // Drop the old surface marks within the radius (the update shows what is there now).
  for (const std::uint32_t i : marked_list_) {
    if (surface_seen_[i] == kNever) continue;
    const Cell c{static_cast<int>(i % costmap_.Width()), static_cast<int>(i / costmap_.Width())};
    if ((map.CellCenter(c) - centre).norm() <= radius_m) {
      surface_seen_[i] = kNever;
      Touch(i);
    }
  }
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite() || (p - centre).norm() > radius_m) continue;
    const auto cell = map.CellAt(p.x(), p.y());
    if (!cell || IsMapWall(p)) continue;
    const std::size_t i = costmap_.Index(*cell);
    if (costmap_.StaticData()[i] == kLethalCost) continue;
    surface_seen_[i] = t;
    Touch(i);
  }
}

std::size_t ObstacleLayer::Apply(double now_s) {
  const double t = now_s - Epoch(now_s);
  for (const std::uint32_t i : marked_list_) Touch(i);  // decay: re-check every marked cell
  std::vector<std::uint32_t> still_marked;
  const int width = costmap_.Width();
  for (const std::uint32_t i : touched_list_) {
    touched_[i] = 0;
    const bool marked = Marked(i, t);
    costmap_.SetLive({static_cast<int>(i % width), static_cast<int>(i / width)}, marked);
    if (marked) still_marked.push_back(i);
  }
  touched_list_.clear();
  marked_list_ = std::move(still_marked);
  return costmap_.UpdateLive();
}

void ObstacleLayer::Clear() {
  std::vector<std::uint32_t> cells = marked_list_;
  cells.insert(cells.end(), touched_list_.begin(), touched_list_.end());
  for (const std::uint32_t i : cells) {
    ray_seen_[i] = kNever;
    surface_seen_[i] = kNever;
    Touch(i);
  }
}

std::vector<Cell> ObstacleLayer::MarkedCells() const {
  std::vector<Cell> cells;
  const int width = costmap_.Width();
  for (const std::uint32_t i : marked_list_)
    cells.push_back({static_cast<int>(i % width), static_cast<int>(i / width)});
  return cells;
}

double ObstacleLayer::Epoch(double now_s) {
  // Times are kept as floats relative to the first one seen: a robot clock in seconds since
  // 1970 would leave a float 128 s of resolution; relative, 8 ms after a day.
  if (!epoch_) epoch_ = now_s;
  return *epoch_;
}

}  // namespace holonav::nav
