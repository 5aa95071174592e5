#include "planning/landmarks.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

#include "planning/lattice.h"

namespace holonav::nav {

void Landmarks::Update(const Costmap& costmap, const std::uint64_t (&step_units)[2][256],
                       int count) {
  count = std::max(count, 0);
  std::uint32_t step[2][256];
  for (int d = 0; d < 2; ++d)
    for (int c = 0; c < 256; ++c)
      step[d][c] = static_cast<std::uint32_t>(std::min<std::uint64_t>(
          step_units[d][c] >> kShift, std::uint64_t{0xffffffffu} - 1));  // rounded down
  const bool same_steps = std::equal(&step[0][0], &step[0][0] + 512, &step_[0][0]);
  if (costmap_ == &costmap && revision_ == costmap.StaticRevision() && count_ == count &&
      same_steps)
    return;
  costmap_ = &costmap;
  revision_ = costmap.StaticRevision();
  count_ = count;
  std::copy(&step[0][0], &step[0][0] + 512, &step_[0][0]);
  width_ = costmap.Width();
  height_ = costmap.Height();
  cells_ = static_cast<std::size_t>(width_) * height_;
  landmark_cells_.clear();
  goal_distance_.clear();
  distance_.clear();
  if (count <= 0) return;
  // The first flood starts in the largest connected part of the map (a scanned map has small
  // enclosed pockets; landmarks there would bound nothing else), at its cell nearest the centre.
  const std::vector<std::uint32_t> part = Parts();
  std::vector<std::size_t> size;
  for (const std::uint32_t p : part)
    if (p != kUnreached) {
      if (p >= size.size()) size.resize(p + 1, 0);
      ++size[p];
    }
  if (size.empty()) {  // nothing traversable: no bounds
    count_ = 0;
    return;
  }
  const std::uint32_t largest =
      static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::uint32_t first = kUnreached;
  double nearest = INFINITY;
  for (std::size_t i = 0; i < cells_; ++i) {
    if (part[i] != largest) continue;
    const double d = std::hypot(static_cast<double>(i % width_) - width_ / 2.0,
                                static_cast<double>(i / width_) - height_ / 2.0);
    if (d < nearest) {
      nearest = d;
      first = static_cast<std::uint32_t>(i);
    }
  }
  std::vector<std::uint32_t> from_first;
  Flood(first, from_first);
  std::vector<std::uint32_t> nearest_landmark = from_first;  // distance to the set (or first)
  distance_.assign(static_cast<std::size_t>(count) * cells_, kUnreached);
  for (int k = 0; k < count; ++k) {
    std::uint32_t far = first, far_distance = 0;
    for (std::size_t i = 0; i < cells_; ++i) {
      const std::uint32_t d = nearest_landmark[i];
      if (d != kUnreached && d > far_distance) {
        far_distance = d;
        far = static_cast<std::uint32_t>(i);
      }
    }
    landmark_cells_.push_back(far);
    std::vector<std::uint32_t> from_landmark;
    Flood(far, from_landmark);
    std::copy(from_landmark.begin(), from_landmark.end(),
              distance_.begin() + static_cast<std::ptrdiff_t>(k * cells_));
    for (std::size_t i = 0; i < cells_; ++i) {
      if (k == 0)
        nearest_landmark[i] = from_landmark[i];
      else
        nearest_landmark[i] = std::min(nearest_landmark[i], from_landmark[i]);
    }
  }
}

void Landmarks::SetGoal(std::uint32_t goal_index) {
  goal_distance_.resize(static_cast<std::size_t>(count_));
  for (int k = 0; k < count_; ++k)
    goal_distance_[static_cast<std::size_t>(k)] = distance_[k * cells_ + goal_index];
}

std::vector<std::uint32_t> Landmarks::Parts() const {
  const std::uint8_t* cost = costmap_->StaticData();
  std::vector<std::uint32_t> part(cells_, kUnreached);
  std::vector<std::uint32_t> queue;
  std::uint32_t parts = 0;
  for (std::size_t start = 0; start < cells_; ++start) {
    if (part[start] != kUnreached || cost[start] >= kInscribedCost) continue;
    part[start] = parts;
    queue.assign(1, static_cast<std::uint32_t>(start));
    while (!queue.empty()) {
      const std::uint32_t i = queue.back();
      queue.pop_back();
      ForEachLatticeStep(cost, width_, height_, static_cast<int>(i % width_),
                         static_cast<int>(i / width_), [&](std::uint32_t j, int, int, bool) {
                           if (part[j] == kUnreached) {
                             part[j] = parts;
                             queue.push_back(j);
                           }
                         });
    }
    ++parts;
  }
  return part;
}

void Landmarks::Flood(std::uint32_t from, std::vector<std::uint32_t>& out) const {
  const std::uint8_t* cost = costmap_->StaticData();
  out.assign(cells_, kUnreached);
  using Entry = std::pair<std::uint64_t, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  out[from] = 0;
  open.push({0, from});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > out[i]) continue;
    ForEachLatticeStep(
        cost, width_, height_, static_cast<int>(i % width_), static_cast<int>(i / width_),
        [&, d = d, i = i](std::uint32_t j, int, int, bool diagonal) {
          // Symmetric: the cheaper of the two directions of this step.
          const std::uint64_t step = std::min(step_[diagonal][cost[j]], step_[diagonal][cost[i]]);
          const std::uint64_t next = d + step;
          if (next >= kUnreached) return;  // beyond what 32 bits hold: no bound there
          if (next < out[j]) {
            out[j] = static_cast<std::uint32_t>(next);
            open.push({next, j});
          }
        });
  }
}

}  // namespace holonav::nav
