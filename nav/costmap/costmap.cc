#include "costmap/costmap.h"

#include <atomic>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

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

namespace {

std::uint64_t NextRevision() {
  // Unique across all costmaps: a costmap assigned over another (same address) must not look
  // unchanged to a cache keyed on its revision.
  static std::atomic<std::uint64_t> last_revision{0};
  return ++last_revision;
}

/// Distances (cells) of every cell of `free_mask` (255 free, 0 obstacle) to the nearest obstacle.
cv::Mat DistanceTransform(const cv::Mat& free_mask) {
  cv::Mat distance;
  cv::distanceTransform(free_mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return distance;
}

/// Sets the half-cell lattice points of cell (x, y)'s square (its corners, edge midpoints and
/// centre: lattice columns 2x .. 2x + 2, rows likewise) in a lattice mask with `stride` bytes a
/// row, whose point (0, 0) is the corner of cell (0, 0).
void SetSquare(std::uint8_t* mask, std::size_t stride, int x, int y, std::uint8_t value) {
  for (int dv = 0; dv < 3; ++dv)
    std::memset(mask + static_cast<std::size_t>(2 * y + dv) * stride + 2 * x, value, 3);
}

/// Distances (half cells) from the points of the half-cell lattice over cells [x0, x1] x [y0, y1]
/// (lattice columns 2 x0 .. 2 x1 + 2, rows likewise: each cell's corners, edge midpoints and
/// centre) to the nearest square of a cell where `is_obstacle(cell index)`. Exact: a square's
/// sides lie on lattice lines, so its point nearest to a lattice point (the point clamped into
/// the square) is a lattice point of the square, and those are the ones zeroed.
template <class IsObstacle>
cv::Mat LatticeDistance(int x0, int y0, int x1, int y1, int map_width, IsObstacle is_obstacle) {
  const int w = 2 * (x1 - x0 + 1) + 1, h = 2 * (y1 - y0 + 1) + 1;
  cv::Mat free_mask(h, w, CV_8UC1, cv::Scalar(255));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if (is_obstacle(static_cast<std::size_t>(y) * map_width + x))
        SetSquare(free_mask.data, free_mask.step, x - x0, y - y0, 0);
    }
  }
  return DistanceTransform(free_mask);
}

/// Euclidean distances (pixels) from the pixels of rows [r0, r1] x columns [c0, c1] of a w x h
/// obstacle mask (row-major, nonzero: obstacle) to its nearest obstacle pixel, exact where it is
/// at most `reach` pixels away (the square root of the integer squared distance, as OpenCV's
/// DIST_MASK_PRECISE gives), and never less than the truth beyond (kFar where no obstacle is
/// that near a row); row-major, (r1 - r0 + 1) x (c1 - c0 + 1). Separable
/// (Felzenszwalb and Huttenlocher, "Distance transforms of sampled functions", Theory of
/// Computing 2012): the distance along each column over the whole mask (`column`), then the
/// lower envelope of the parabolas (u - x)^2 + g(x)^2 with g(x) <= reach along the wanted rows
/// only (`apex`: their x, `begins`: where each becomes the lowest, `height`: g^2): for a window
/// round a change, about half the rows of OpenCV's transform of the whole window, and few
/// parabolas in the open.
constexpr float kFar = 1e6f;
std::vector<float> ExactDistances(const std::vector<std::uint8_t>& obstacle, int w, int h, int r0,
                                  int r1, int c0, int c1, int reach) {
  const int none = reach + 1;  // no obstacle within reach along the column
  // Along the columns: down, then up, row by row (the inner loops run along memory).
  std::vector<int> column(static_cast<std::size_t>(w) * h);
  for (int x = 0; x < w; ++x) column[x] = obstacle[x] ? 0 : none;
  for (int y = 1; y < h; ++y) {
    const std::uint8_t* o = &obstacle[static_cast<std::size_t>(y) * w];
    const int* above = &column[static_cast<std::size_t>(y - 1) * w];
    int* row = &column[static_cast<std::size_t>(y) * w];
    for (int x = 0; x < w; ++x) row[x] = o[x] ? 0 : std::min(none, above[x] + 1);
  }
  for (int y = h - 2; y >= 0; --y) {
    const int* below = &column[static_cast<std::size_t>(y + 1) * w];
    int* row = &column[static_cast<std::size_t>(y) * w];
    for (int x = 0; x < w; ++x) row[x] = std::min(row[x], below[x] + 1);
  }
  // Along the wanted rows: the lower envelope of the columns' parabolas, evaluated at the
  // wanted columns.
  const int out_w = c1 - c0 + 1;
  std::vector<float> out(static_cast<std::size_t>(r1 - r0 + 1) * out_w, kFar);
  std::vector<int> apex(w);
  std::vector<double> begins(w + 1), height(w);
  for (int y = r0; y <= r1; ++y) {
    const int* row = &column[static_cast<std::size_t>(y) * w];
    int k = -1;
    for (int q = 0; q < w; ++q) {
      if (row[q] >= none) continue;
      const double fq = static_cast<double>(row[q]) * row[q];
      height[q] = fq;
      double s = -INFINITY;
      while (k >= 0) {
        const int p = apex[k];
        s = ((fq + double(q) * q) - (height[p] + double(p) * p)) / (2.0 * (q - p));
        if (s > begins[k]) break;
        --k;
      }
      ++k;
      apex[k] = q;
      begins[k] = k == 0 ? -INFINITY : s;
      begins[k + 1] = INFINITY;
    }
    if (k < 0) continue;  // no obstacle within reach of this row: kFar
    float* o = &out[static_cast<std::size_t>(y - r0) * out_w];
    int j = 0;
    for (int u = c0; u <= c1; ++u) {
      while (begins[j + 1] < u) ++j;
      const double du = u - apex[j];
      o[u - c0] = static_cast<float>(std::sqrt(du * du + height[apex[j]]));
    }
  }
  return out;
}

}  // namespace

Costmap::Costmap(const OccupancyGrid& map, const CostmapOptions& options)
    : map_(map),
      options_(options),
      width_(map.width),
      height_(map.height),
      lattice_width_(2 * map.width + 1),
      origin_cos_(std::cos(map.origin.z())),
      origin_sin_(std::sin(map.origin.z())) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  static_obstacle_.assign(n, 0);
  runtime_obstacle_.assign(n, 0);
  live_obstacle_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int8_t v = map_.data[i];
    static_obstacle_[i] =
        (v >= options_.occupied_threshold || (v == kUnknown && options_.unknown_is_obstacle)) ? 1
                                                                                              : 0;
  }
  Reinflate();
}

std::uint8_t Costmap::CellCost(std::size_t i, double metres) const {
  // Nav2 / costmap_2d: the distance between cell centres; obstacle cells have d = 0 (lethal).
  std::uint8_t cost = metres > 0.0 ? InflationCost(metres, options_) : kLethalCost;
  if (!options_.unknown_is_obstacle && map_.data[i] == kUnknown && cost < kInscribedCost) {
    cost = kUnknownCost;
  }
  return cost;
}

void Costmap::Reinflate() {
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  bool any_live = false;
  cv::Mat free_mask(height_, width_, CV_8UC1);
  for (std::size_t i = 0; i < n; ++i) {
    free_mask.data[i] = (static_obstacle_[i] || runtime_obstacle_[i]) ? 0 : 255;
    any_live |= live_obstacle_[i] != 0;
  }
  const cv::Mat distance = DistanceTransform(free_mask);
  static_cost_.resize(n);
  static_distance_m_.resize(n);
  const float* d = distance.ptr<float>();
  for (std::size_t i = 0; i < n; ++i) {
    const double metres = d[i] * map_.resolution;
    static_distance_m_[i] = static_cast<float>(metres);
    static_cost_[i] = CellCost(i, metres);
  }
  cost_ = static_cost_;
  distance_m_ = static_distance_m_;
  if (any_live) {
    for (std::size_t i = 0; i < n; ++i) {
      if (live_obstacle_[i]) free_mask.data[i] = 0;
    }
    const cv::Mat with_live = DistanceTransform(free_mask);
    const float* dl = with_live.ptr<float>();
    for (std::size_t i = 0; i < n; ++i) {
      const double metres = dl[i] * map_.resolution;
      distance_m_[i] = static_cast<float>(metres);
      cost_[i] = CellCost(i, metres);
    }
  }
  const cv::Mat lattice =
      LatticeDistance(0, 0, width_ - 1, height_ - 1, width_, [&](std::size_t i) {
        return static_obstacle_[i] || runtime_obstacle_[i] || live_obstacle_[i];
      });
  clearance_m_.resize(static_cast<std::size_t>(lattice.rows) * lattice.cols);
  const float* l = lattice.ptr<float>();
  const double half_cell = 0.5 * map_.resolution, cap = options_.inflation_radius_m;
  for (std::size_t i = 0; i < clearance_m_.size(); ++i) {
    clearance_m_[i] = static_cast<float>(std::min(l[i] * half_cell, cap));
  }
  dirty_.reset();
  changes_.clear();
  revision_ = NextRevision();
  static_revision_ = revision_;
}

void Costmap::SetLive(const Cell& c, bool occupied) {
  if (!Contains(c)) return;
  std::uint8_t& v = live_obstacle_[Index(c)];
  if ((v != 0) == occupied) return;
  v = occupied ? 1 : 0;
  if (!dirty_) {
    dirty_ = Box{c.x, c.y, c.x, c.y};
  } else {
    dirty_->x0 = std::min(dirty_->x0, c.x);
    dirty_->y0 = std::min(dirty_->y0, c.y);
    dirty_->x1 = std::max(dirty_->x1, c.x);
    dirty_->y1 = std::max(dirty_->y1, c.y);
  }
}

std::size_t Costmap::UpdateLive() {
  if (!dirty_) return 0;
  // A cell's cost depends on the obstacles within the inflation radius (beyond it the cost is 0
  // whatever the distance), so the cells that can change lie within `reach` of a changed cell
  // (`core`), and their distances up to the radius need only the obstacles within `reach` of
  // the core (`window`). Distances beyond the radius are kept as the smaller of the static
  // layer's and the window's (exact up to the inflation radius, never below the truth).
  const int reach = static_cast<int>(std::ceil(options_.inflation_radius_m / map_.resolution)) + 1;
  auto grow = [&](const Box& b, int by) {
    return Box{std::max(0, b.x0 - by), std::max(0, b.y0 - by), std::min(width_ - 1, b.x1 + by),
               std::min(height_ - 1, b.y1 + by)};
  };
  const Box core = grow(*dirty_, reach);
  const Box window = grow(core, reach);
  const int ww = window.x1 - window.x0 + 1, wh = window.y1 - window.y0 + 1;
  // The window's obstacles, cell by cell and on the half-cell lattice (each cell's square: its
  // 3 x 3 lattice points).
  const int lw = 2 * ww + 1, lh = 2 * wh + 1;
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(ww) * wh);
  std::vector<std::uint8_t> lattice_points(static_cast<std::size_t>(lw) * lh, 0);
  for (int y = 0; y < wh; ++y) {
    for (int x = 0; x < ww; ++x) {
      const std::size_t i = Index({window.x0 + x, window.y0 + y});
      const bool obstacle = static_obstacle_[i] || runtime_obstacle_[i] || live_obstacle_[i];
      cells[static_cast<std::size_t>(y) * ww + x] = obstacle;
      if (obstacle) SetSquare(lattice_points.data(), lw, x, y, 1);
    }
  }
  // The cells' distances from every obstacle in the window (as OpenCV's transform of it gave),
  // the lattice's only up to the cap.
  const int cw = core.x1 - core.x0 + 1;
  const std::vector<float> distance =
      ExactDistances(cells, ww, wh, core.y0 - window.y0, core.y1 - window.y0, core.x0 - window.x0,
                     core.x1 - window.x0, ww + wh);
  for (int y = core.y0; y <= core.y1; ++y) {
    const float* row = &distance[static_cast<std::size_t>(y - core.y0) * cw];
    for (int x = core.x0; x <= core.x1; ++x) {
      const std::size_t i = Index({x, y});
      const double metres =
          std::min<double>(row[x - core.x0] * map_.resolution, static_distance_m_[i]);
      distance_m_[i] = static_cast<float>(metres);
      cost_[i] = live_obstacle_[i] ? kLethalCost : CellCost(i, metres);
    }
  }
  // The clearance at the core's lattice points, from the window's obstacles: exact up to the
  // inflation radius (every obstacle that near is in the window), capped there as everywhere.
  const int lattice_x0 = 2 * (core.x0 - window.x0), lattice_x1 = 2 * (core.x1 - window.x0) + 2;
  const int lattice_y0 = 2 * (core.y0 - window.y0), lattice_y1 = 2 * (core.y1 - window.y0) + 2;
  const std::vector<float> lattice = ExactDistances(lattice_points, lw, lh, lattice_y0, lattice_y1,
                                                    lattice_x0, lattice_x1, 2 * reach);
  const int lattice_out_w = lattice_x1 - lattice_x0 + 1;
  const double half_cell = 0.5 * map_.resolution, cap = options_.inflation_radius_m;
  for (int j = 2 * core.y0; j <= 2 * core.y1 + 2; ++j) {
    const float* row = &lattice[static_cast<std::size_t>(j - 2 * core.y0) * lattice_out_w];
    float* out = &clearance_m_[static_cast<std::size_t>(j) * lattice_width_];
    for (int i = 2 * core.x0; i <= 2 * core.x1 + 2; ++i) {
      out[i] = static_cast<float>(std::min(row[i - 2 * core.x0] * half_cell, cap));
    }
  }
  const std::uint64_t from = revision_;
  revision_ = NextRevision();
  changes_.push_back({from, revision_, core});
  if (changes_.size() > 64) changes_.erase(changes_.begin());
  dirty_.reset();
  return static_cast<std::size_t>(core.x1 - core.x0 + 1) * (core.y1 - core.y0 + 1);
}

std::optional<Costmap::Box> Costmap::ChangedSince(std::uint64_t revision) const {
  if (revision == revision_) return Box{0, 0, -1, -1};  // nothing: an empty box
  std::optional<Box> box;
  bool found = false;
  for (const Change& c : changes_) {
    if (c.from == revision) found = true;
    if (!found) continue;
    if (!box) {
      box = c.box;
    } else {
      box->x0 = std::min(box->x0, c.box.x0);
      box->y0 = std::min(box->y0, c.box.y0);
      box->x1 = std::max(box->x1, c.box.x1);
      box->y1 = std::max(box->y1, c.box.y1);
    }
  }
  if (!found) return std::nullopt;
  return box;
}

std::uint8_t Costmap::CostAt(double x, double y) const {
  const auto cell = map_.CellAt(x, y);
  return cell ? Cost(*cell) : kLethalCost;
}

std::optional<Costmap::LatticeSquare> Costmap::LatticeSquareAt(double x, double y) const {
  const double dx = x - map_.origin.x(), dy = y - map_.origin.y();
  // Lattice coordinates: twice the cell coordinates in the grid's own axes.
  const double u = 2.0 * (origin_cos_ * dx + origin_sin_ * dy) / map_.resolution;
  const double v = 2.0 * (-origin_sin_ * dx + origin_cos_ * dy) / map_.resolution;
  if (!(u >= 0.0 && v >= 0.0 && u < 2.0 * width_ && v < 2.0 * height_)) return std::nullopt;
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  return LatticeSquare{&clearance_m_[static_cast<std::size_t>(j) * lattice_width_ + i], u - i,
                       v - j};
}

double Costmap::Clearance(const LatticeSquare& square) const {
  // Each of the 4 lattice points around (u, v) bounds the distance from below by its own less
  // the way to it (the distance is 1-Lipschitz); the best of them is the tightest.
  const float* row0 = square.row0;
  const float* row1 = row0 + lattice_width_;
  const double fu = square.fu, fv = square.fv, half_cell = 0.5 * map_.resolution;
  const double gu = 1.0 - fu, gv = 1.0 - fv;
  const double best = std::max(std::max(row0[0] - half_cell * std::sqrt(fu * fu + fv * fv),
                                        row0[1] - half_cell * std::sqrt(gu * gu + fv * fv)),
                               std::max(row1[0] - half_cell * std::sqrt(fu * fu + gv * gv),
                                        row1[1] - half_cell * std::sqrt(gu * gu + gv * gv)));
  return std::max(0.0, best);
}

double Costmap::ClearanceAt(double x, double y) const {
  const auto square = LatticeSquareAt(x, y);
  return square ? Clearance(*square) : 0.0;
}

bool Costmap::ClearanceBelow(double x, double y, double floor_m) const {
  const auto square = LatticeSquareAt(x, y);
  if (!square) return 0.0 < floor_m;
  const float* row0 = square->row0;
  const float* row1 = row0 + lattice_width_;
  // Clearance's best term lies between the largest lattice value (its way to the point is
  // >= 0) and the smallest less half a cell's diagonal (the way is at most that), also as
  // rounded; and its values are >= 0.
  const double most = std::max(std::max(row0[0], row0[1]), std::max(row1[0], row1[1]));
  if (most < floor_m) return true;
  const double least = std::min(std::min(row0[0], row0[1]), std::min(row1[0], row1[1])) -
                       0.5 * map_.resolution * std::sqrt(2.0);
  if (least >= floor_m) return false;
  return Clearance(*square) < floor_m;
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
