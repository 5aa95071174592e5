#include "planning/grid_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "planning/segment.h"

namespace holonav::nav {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr std::uint32_t kNoParent = 0xffffffffu;

double Octile(int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  return (dx + dy) + (kSqrt2 - 2.0) * std::min(dx, dy);
}

double Millis(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

Plan Failure(PlanStatus status, std::string reason, std::chrono::steady_clock::time_point start) {
  Plan plan;
  plan.status = status;
  plan.reason = std::move(reason);
  plan.plan_ms = Millis(start);
  return plan;
}

}  // namespace

GridPlanner::GridPlanner(const Costmap& costmap, const GridPlannerOptions& options)
    : costmap_(costmap), options_(options) {
  const std::size_t n = static_cast<std::size_t>(costmap.Width()) * costmap.Height();
  g_.resize(n);
  parent_.resize(n);
  seen_.assign(n, 0);
  closed_.assign(n, 0);
  heap_.reserve(1024);
}

Plan GridPlanner::PlanPath(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  const auto begin = std::chrono::steady_clock::now();
  const OccupancyGrid& map = costmap_.Map();
  const auto start_cell = map.CellAt(start.x(), start.y());
  if (!start_cell)
    return Failure(PlanStatus::kStartOutsideMap, "the start is outside the map", begin);
  const auto goal_cell = map.CellAt(goal.x(), goal.y());
  if (!goal_cell) return Failure(PlanStatus::kGoalOutsideMap, "the goal is outside the map", begin);
  Plan plan = PlanCells(*start_cell, *goal_cell);
  if (plan.found()) {
    plan.path.front() = start;  // exact end points (inside the first and last cells)
    plan.path.back() = goal;
    if (plan.path.size() == 1) plan.path.push_back(goal);
    plan.length = PathLength(plan.path);
  }
  plan.plan_ms = Millis(begin);
  return plan;
}

Plan GridPlanner::PlanCells(const Cell& start, const Cell& goal) {
  const auto begin = std::chrono::steady_clock::now();
  if (!costmap_.Contains(start))
    return Failure(PlanStatus::kStartOutsideMap, "the start is outside the map", begin);
  if (!costmap_.Contains(goal))
    return Failure(PlanStatus::kGoalOutsideMap, "the goal is outside the map", begin);
  if (!costmap_.Traversable(start)) {
    return Failure(PlanStatus::kStartOccupied,
                   "the start is in an obstacle (or too close to one for the robot)", begin);
  }
  if (!costmap_.Traversable(goal)) {
    return Failure(PlanStatus::kGoalOccupied,
                   "the goal is in an obstacle (or too close to one for the robot)", begin);
  }
  if (++generation_ == 0) {  // wrapped: forget everything once
    std::fill(seen_.begin(), seen_.end(), 0);
    std::fill(closed_.begin(), closed_.end(), 0);
    generation_ = 1;
  }
  const int width = costmap_.Width();
  const std::uint8_t* cost = costmap_.Data();
  auto index = [width](int x, int y) { return static_cast<std::uint32_t>(y) * width + x; };
  const std::uint32_t start_index = index(start.x, start.y);
  const std::uint32_t goal_index = index(goal.x, goal.y);
  const double weight = options_.cost_weight / 252.0;
  const double h_weight = options_.heuristic_weight;
  heap_.clear();
  auto push = [&](std::uint32_t i, double f) {
    heap_.emplace_back(-f, i);  // max-heap on -f
    std::push_heap(heap_.begin(), heap_.end());
  };
  g_[start_index] = 0.0;
  parent_[start_index] = kNoParent;
  seen_[start_index] = generation_;
  push(start_index, h_weight * Octile(goal.x - start.x, goal.y - start.y));
  expanded_ = 0;
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  bool found = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end());
    const std::uint32_t current = heap_.back().second;
    heap_.pop_back();
    if (closed_[current] == generation_) continue;
    closed_[current] = generation_;
    ++expanded_;
    if (current == goal_index) {
      found = true;
      break;
    }
    const int cx = static_cast<int>(current % width);
    const int cy = static_cast<int>(current / width);
    for (int k = 0; k < 8; ++k) {
      const Cell next{cx + kDx[k], cy + kDy[k]};
      if (!costmap_.Contains(next)) continue;
      const std::uint32_t ni = index(next.x, next.y);
      const std::uint8_t c = cost[ni];
      if (c >= kInscribedCost || closed_[ni] == generation_) continue;
      double length = 1.0;
      if (k >= 4) {  // diagonal: no corner cutting
        if (cost[index(cx + kDx[k], cy)] >= kInscribedCost ||
            cost[index(cx, cy + kDy[k])] >= kInscribedCost)
          continue;
        length = kSqrt2;
      }
      const double g = g_[current] + length * (1.0 + weight * c);
      if (seen_[ni] == generation_ && g >= g_[ni]) continue;
      seen_[ni] = generation_;
      g_[ni] = g;
      parent_[ni] = current;
      push(ni, g + h_weight * Octile(goal.x - next.x, goal.y - next.y));
    }
  }
  if (!found)
    return Failure(PlanStatus::kNoPath, "no path: the goal cannot be reached from the start",
                   begin);
  std::vector<Cell> cells;
  for (std::uint32_t i = goal_index; i != kNoParent; i = parent_[i]) {
    cells.push_back({static_cast<int>(i % width), static_cast<int>(i / width)});
  }
  std::reverse(cells.begin(), cells.end());
  Plan plan;
  plan.status = PlanStatus::kFound;
  double raw = 0.0;
  for (std::size_t i = 1; i < cells.size(); ++i) {
    raw += std::hypot(cells[i].x - cells[i - 1].x, cells[i].y - cells[i - 1].y);
  }
  plan.raw_length = raw * costmap_.Resolution();
  const std::vector<Cell> waypoints = options_.smooth ? Smooth(cells) : cells;
  for (const Cell& c : waypoints) plan.path.push_back(costmap_.Map().CellCenter(c));
  plan.length = PathLength(plan.path);
  plan.plan_ms = Millis(begin);
  return plan;
}

bool GridPlanner::LineTraversable(const Cell& a, const Cell& b, std::uint8_t max_cost) const {
  const OccupancyGrid& map = costmap_.Map();
  return SegmentTraversable(costmap_, map.CellCenter(a), map.CellCenter(b), max_cost);
}

std::vector<Cell> GridPlanner::Smooth(const std::vector<Cell>& cells) const {
  if (cells.size() <= 2) return cells;
  std::vector<Cell> out = {cells.front()};
  std::size_t i = 0;
  while (i + 1 < cells.size()) {
    std::size_t j = i + 1;
    std::uint8_t max_cost = std::max(costmap_.Cost(cells[i]), costmap_.Cost(cells[j]));
    while (j + 1 < cells.size()) {
      const std::uint8_t next_max = std::max(max_cost, costmap_.Cost(cells[j + 1]));
      if (!LineTraversable(cells[i], cells[j + 1], next_max)) break;
      max_cost = next_max;
      ++j;
    }
    out.push_back(cells[j]);
    i = j;
  }
  return out;
}

}  // namespace holonav::nav
