#include "planning/grid_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "planning/lattice.h"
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
    : costmap_(costmap),
      options_(options),
      width_(costmap.Width()),
      height_(costmap.Height()),
      cost_(costmap.Data()) {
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
  BeginSearch(start, goal);
  const bool found = options_.jump_points ? SearchJumpPoints() : SearchNeighbours();
  if (!found)
    return Failure(PlanStatus::kNoPath, "no path: the goal cannot be reached from the start",
                   begin);
  // The parent chain, goal first: neighbours (A*) or the ends of straight and diagonal runs
  // (jump points); each run is filled in cell by cell.
  auto cell_of = [this](std::uint32_t i) {
    return Cell{static_cast<int>(i % width_), static_cast<int>(i / width_)};
  };
  std::vector<Cell> cells = {cell_of(goal_index_)};
  for (std::uint32_t i = goal_index_; parent_[i] != kNoParent; i = parent_[i]) {
    const Cell to = cell_of(parent_[i]);
    Cell c = cells.back();
    const int sx = to.x > c.x ? 1 : (to.x < c.x ? -1 : 0);
    const int sy = to.y > c.y ? 1 : (to.y < c.y ? -1 : 0);
    while (c.x != to.x || c.y != to.y) {
      c = {c.x + sx, c.y + sy};
      cells.push_back(c);
    }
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

double GridPlanner::LastCost() const {
  return static_cast<double>(g_[goal_index_]) / kUnitsPerCell;
}

void GridPlanner::BeginSearch(const Cell& start, const Cell& goal) {
  if (generation_ >= kMaxGeneration) {  // about to wrap: forget everything once
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 0;
  }
  ++generation_;
  open_ = 2 * generation_;
  closed_ = open_ + 1;
  goal_ = goal;
  goal_index_ = Index(goal.x, goal.y);
  cost_ = costmap_.Data();
  const bool use_landmarks = options_.landmarks > 0 && options_.cost_weight != 0.0;
  landmarks_.Update(costmap_, step_units_, use_landmarks ? options_.landmarks : 0);
  landmarks_.SetGoal(goal_index_);
  const std::uint32_t start_index = Index(start.x, start.y);
  heap_.clear();
  g_[start_index] = 0;
  parent_[start_index] = kNoParent;
  stamp_[start_index] = open_;
  const std::uint64_t h = Heuristic(start.x, start.y);
  Push(h, h, start_index);
  expanded_ = 0;
}

std::uint64_t GridPlanner::Heuristic(int x, int y) const {
  // Octile distance in the same fixed point as the steps: the exact cost of the shortest
  // obstacle-free path, so admissible and consistent (cell costs only add to it).
  const std::uint64_t dx = std::abs(goal_.x - x), dy = std::abs(goal_.y - y);
  std::uint64_t h =
      kDiagonalUnits * std::min(dx, dy) + kStraightUnits * (std::max(dx, dy) - std::min(dx, dy));
  // The landmarks' bound where there are any (both admissible and consistent, so their maximum
  // is too).
  if (landmarks_.Count() > 0) h = std::max(h, landmarks_.LowerBound(Index(x, y)));
  if (options_.heuristic_weight == 1.0) return h;
  return static_cast<std::uint64_t>(
      std::llround(options_.heuristic_weight * static_cast<double>(h)));
}

void GridPlanner::Push(std::uint64_t f, std::uint64_t h, std::uint32_t index) {
  heap_.push_back({f, h, index});
  std::push_heap(heap_.begin(), heap_.end(), ExpandsLater);
}

bool GridPlanner::PopOpen(std::uint32_t* index) {
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), ExpandsLater);
    const std::uint32_t i = heap_.back().index;
    heap_.pop_back();
    if (stamp_[i] == closed_) continue;  // a stale copy: expanded with a smaller g already
    stamp_[i] = closed_;
    ++expanded_;
    *index = i;
    return true;
  }
  return false;
}

void GridPlanner::Relax(std::uint32_t from, int x, int y, std::uint64_t step) {
  const std::uint32_t to = Index(x, y);
  if (stamp_[to] == closed_) return;
  const std::uint64_t g = g_[from] + step;
  if (stamp_[to] == open_ && g >= g_[to]) return;
  stamp_[to] = open_;
  g_[to] = g;
  parent_[to] = from;
  const std::uint64_t h = Heuristic(x, y);
  Push(g + h, h, to);
}

bool GridPlanner::SearchNeighbours() {
  std::uint32_t current = 0;
  while (PopOpen(&current)) {
    if (current == goal_index_) return true;
    ExpandNeighbours(current);
  }
  return false;
}

void GridPlanner::ExpandNeighbours(std::uint32_t current) {
  ForEachLatticeStep(cost_, width_, height_, static_cast<int>(current % width_),
                     static_cast<int>(current / width_),
                     [&](std::uint32_t next, int x, int y, bool diagonal) {
                       Relax(current, x, y, step_units_[diagonal][cost_[next]]);
                     });
}

// Jump Point Search (Harabor & Grastien, AAAI 2011) without corner cutting. Among paths of
// equal cost it keeps one canonical path, diagonal steps first, and expands only the cells
// where that path can turn: the jump points. The rules without corner cutting:
//  - a diagonal run (dx, dy) goes on to (dx, 0), (0, dy) and (dx, dy) only: every other
//    neighbour is reached as cheaply without passing through the cell;
//  - a straight run (dx, 0) goes on to (dx, 0); a side cell (0, s) is forced (and with it
//    (dx, s)) when it is free and the cell behind it, (-dx, s), is not: no diagonal step from
//    the previous cell reaches it.
// A diagonal run stops where a straight run in one of its two components finds a jump point.
// Where cell costs count, runs pass only through open cells (run_bits.h: cost 0, no costly
// neighbour), where every step of a length costs the same; any other traversable cell is
// expanded neighbour by neighbour, as A* does. So the same optimum with costs, and pure jump
// point search where they do not count.
int GridPlanner::JumpDiagonal(int x, int y, int dx, int dy) const {
  for (int n = 1;; ++n) {
    if (!Free(x + dx, y) || !Free(x, y + dy) || !Free(x + dx, y + dy)) return 0;
    x += dx;
    y += dy;
    if ((x == goal_.x && y == goal_.y) || !runs_.Open(x, y) ||
        runs_.Run(x, y, dx, 0, goal_.x, goal_.y) > 0 ||
        runs_.Run(x, y, 0, dy, goal_.x, goal_.y) > 0)
      return n;
  }
}

bool GridPlanner::SearchJumpPoints() {
  runs_.Update(costmap_, options_.cost_weight != 0.0);
  auto sign = [](int v) { return (v > 0) - (v < 0); };
  std::uint32_t current = 0;
  while (PopOpen(&current)) {
    if (current == goal_index_) return true;
    const int x = static_cast<int>(current % width_), y = static_cast<int>(current / width_);
    if (!runs_.Open(x, y)) {  // a costly cell or one next to them: step by step
      ExpandNeighbours(current);
      continue;
    }
    // The directions to run in: all eight from the start, else the pruned set for the run
    // that arrived here.
    int directions[8][2];
    int count = 0;
    auto add = [&](int dx, int dy) {
      directions[count][0] = dx;
      directions[count][1] = dy;
      ++count;
    };
    if (parent_[current] == kNoParent) {
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx != 0 || dy != 0) add(dx, dy);
    } else {
      const int px = static_cast<int>(parent_[current] % width_);
      const int py = static_cast<int>(parent_[current] / width_);
      const int dx = sign(x - px), dy = sign(y - py);
      if (dx != 0 && dy != 0) {
        add(dx, 0);
        add(0, dy);
        add(dx, dy);
      } else if (dx != 0) {
        add(dx, 0);
        for (int s : {-1, 1}) {
          if (Free(x, y + s) && !Free(x - dx, y + s)) {
            add(0, s);
            add(dx, s);
          }
        }
      } else {
        add(0, dy);
        for (int s : {-1, 1}) {
          if (Free(x + s, y) && !Free(x + s, y - dy)) {
            add(s, 0);
            add(s, dy);
          }
        }
      }
    }
    for (int k = 0; k < count; ++k) {
      const int dx = directions[k][0], dy = directions[k][1];
      const bool diagonal = dx != 0 && dy != 0;
      const int n =
          diagonal ? JumpDiagonal(x, y, dx, dy) : runs_.Run(x, y, dx, dy, goal_.x, goal_.y);
      if (n == 0) continue;
      // Every cell of a run costs 0 (or costs do not count).
      Relax(current, x + n * dx, y + n * dy,
            static_cast<std::uint64_t>(n) * step_units_[diagonal][kFreeCost]);
    }
  }
  return false;
}

bool GridPlanner::LineTraversable(const Cell& a, const Cell& b, std::uint8_t max_cost) const {
  const OccupancyGrid& map = costmap_.Map();
  return SegmentTraversable(costmap_, map.CellCenter(a), map.CellCenter(b), max_cost);
}

std::vector<Cell> GridPlanner::Smooth(const std::vector<Cell>& cells) const {
  if (cells.size() <= 2) return cells;
  std::vector<Cell> out = {cells.front()};
  std::vector<std::uint8_t> max_cost;  // max_cost[k]: the costliest of cells[i..i+k]
  std::size_t i = 0;
  while (i + 1 < cells.size()) {
    // The furthest cell the segment from cells[i] reaches, found by doubling the reach, then
    // bisecting between the last that worked and the first that did not: O(n log n) cell
    // checks for a run of n cells where trying each in turn took O(n^2) (long straight runs
    // from the jump points made that the larger part of a plan).
    max_cost.assign(1, costmap_.Cost(cells[i]));
    auto reaches = [&](std::size_t j) {
      while (max_cost.size() <= j - i)
        max_cost.push_back(std::max(max_cost.back(), costmap_.Cost(cells[i + max_cost.size()])));
      return LineTraversable(cells[i], cells[j], max_cost[j - i]);
    };
    const std::size_t last = cells.size() - 1;
    std::size_t good = i + 1, bad = last + 1;  // cells[i] reaches its neighbour: a lattice step
    for (std::size_t step = 2; good < last; step *= 2) {
      const std::size_t j = std::min(i + step, last);
      if (!reaches(j)) {
        bad = j;
        break;
      }
      good = j;
    }
    while (bad - good > 1) {
      const std::size_t mid = good + (bad - good) / 2;
      (reaches(mid) ? good : bad) = mid;
    }
    out.push_back(cells[good]);
    i = good;
  }
  return out;
}

}  // namespace holonav::nav
