#include "planning/grid_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "planning/segment.h"

namespace holonav::nav {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr std::uint32_t kNoParent = 0xffffffffu;
constexpr std::uint32_t kMaxGeneration = 0x7ffffffeu;  // 2·generation + 1 must fit in 32 bits

// Path costs in fixed point, 2^32 units a cell. Integer sums are exact, so paths of equal cost
// tie exactly (doubles summed in different orders differ in their last bits) and the
// tie-break of the open list works. Rounding a step costs at most 2^-33 cells: over a
// 10,000-step path, 1e-9 cells, far below the 1e-6 to which the lattice optimum is checked.
constexpr double kUnitsPerCell = 4294967296.0;
constexpr std::uint64_t kStraightUnits = 4294967296ull;
const std::uint64_t kDiagonalUnits =
    static_cast<std::uint64_t>(std::llround(kSqrt2 * kUnitsPerCell));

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
  stamp_.assign(n, 0);
  heap_.reserve(1024);
  // A step of length l into a cell of cost c costs l (1 + cost_weight c / 252) cells.
  const double weight = options_.cost_weight / 252.0;
  for (int c = 0; c < 256; ++c) {
    step_units_[0][c] =
        static_cast<std::uint64_t>(std::llround(kUnitsPerCell * (1.0 + weight * c)));
    step_units_[1][c] =
        static_cast<std::uint64_t>(std::llround(kSqrt2 * kUnitsPerCell * (1.0 + weight * c)));
  }
}

bool GridPlanner::ExpandsLater(const OpenCell& a, const OpenCell& b) {
  // Smallest f first; among equal f, the cell nearest the goal (smallest h, largest g): on an
  // open floor every cell between start and goal has the same f, and without this A* expands
  // all of them instead of running along one optimal path.
  return a.f > b.f || (a.f == b.f && a.h > b.h);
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
  // One stamp per cell: 2·generation while open (g_ valid), 2·generation + 1 once expanded.
  if (generation_ >= kMaxGeneration) {  // about to wrap: forget everything once
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 0;
  }
  ++generation_;
  const std::uint32_t open = 2 * generation_, closed = open + 1;
  const int width = costmap_.Width(), height = costmap_.Height();
  const std::uint8_t* cost = costmap_.Data();
  auto index = [width](int x, int y) { return static_cast<std::uint32_t>(y) * width + x; };
  const std::uint32_t start_index = index(start.x, start.y);
  const std::uint32_t goal_index = index(goal.x, goal.y);
  auto heuristic = [&](int x, int y) {
    const std::uint64_t dx = std::abs(goal.x - x), dy = std::abs(goal.y - y);
    const std::uint64_t h =
        kDiagonalUnits * std::min(dx, dy) + kStraightUnits * (std::max(dx, dy) - std::min(dx, dy));
    return options_.heuristic_weight == 1.0
               ? h
               : static_cast<std::uint64_t>(
                     std::llround(options_.heuristic_weight * static_cast<double>(h)));
  };
  heap_.clear();
  auto push = [this](std::uint64_t f, std::uint64_t h, std::uint32_t i) {
    heap_.push_back({f, h, i});
    std::push_heap(heap_.begin(), heap_.end(), ExpandsLater);
  };
  g_[start_index] = 0;
  parent_[start_index] = kNoParent;
  stamp_[start_index] = open;
  const std::uint64_t start_h = heuristic(start.x, start.y);
  push(start_h, start_h, start_index);
  expanded_ = 0;
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const std::ptrdiff_t offset[8] = {1,         -1,        width,     -width,
                                    width + 1, 1 - width, width - 1, -width - 1};
  bool found = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), ExpandsLater);
    const std::uint32_t current = heap_.back().index;
    heap_.pop_back();
    if (stamp_[current] == closed) continue;  // a stale copy: expanded with a smaller g
    stamp_[current] = closed;
    ++expanded_;
    if (current == goal_index) {
      found = true;
      break;
    }
    const int cx = static_cast<int>(current % width);
    const int cy = static_cast<int>(current / width);
    const bool border = cx == 0 || cy == 0 || cx == width - 1 || cy == height - 1;
    const std::uint64_t g_current = g_[current];
    for (int k = 0; k < 8; ++k) {
      if (border && !costmap_.Contains({cx + kDx[k], cy + kDy[k]})) continue;
      const std::uint32_t ni = static_cast<std::uint32_t>(current + offset[k]);
      const std::uint8_t c = cost[ni];
      if (c >= kInscribedCost || stamp_[ni] == closed) continue;
      const bool diagonal = k >= 4;
      // No corner cutting: a diagonal step needs both side cells traversable.
      if (diagonal && (cost[current + kDx[k]] >= kInscribedCost ||
                       cost[current + offset[k] - kDx[k]] >= kInscribedCost))
        continue;
      const std::uint64_t g = g_current + step_units_[diagonal][c];
      if (stamp_[ni] == open && g >= g_[ni]) continue;
      stamp_[ni] = open;
      g_[ni] = g;
      parent_[ni] = current;
      const std::uint64_t h = heuristic(cx + kDx[k], cy + kDy[k]);
      push(g + h, h, ni);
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
