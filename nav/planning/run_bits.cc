#include "planning/run_bits.h"

namespace holonav::nav {

void RunBits::Bits::Reset(int c, int r) {
  columns = c;
  rows = r;
  words_per_row = (c + 63) / 64 + 1;
  traversable.assign(static_cast<std::size_t>(r + 2) * words_per_row, 0);
  open.assign(traversable.size(), 0);
}

std::uint64_t RunBits::Bits::Window(const std::vector<std::uint64_t>& bits, std::size_t word,
                                    int c) {
  const std::uint64_t* w = &bits[word];
  const int shift = c & 63;
  return shift == 0 ? w[0] : (w[0] >> shift) | (w[1] << (64 - shift));
}

int RunBits::Bits::East(int column, int row, int goal_column, int goal_row) const {
  const bool goal_ahead = goal_row == row && goal_column > column;
  for (int c = column + 1;; c += 64) {
    if (c >= columns) return 0;  // off the map (the blank word is read below, never past it)
    const std::size_t here = Word(c, row), above = Word(c, row - 1), below = Word(c, row + 1);
    const std::size_t above_behind = Word(c - 1, row - 1), below_behind = Word(c - 1, row + 1);
    // A side cell traversable where the one behind it (a column back) is blocked.
    const std::uint64_t forced =
        (Window(traversable, above, c) & ~Window(traversable, above_behind, c - 1)) |
        (Window(traversable, below, c) & ~Window(traversable, below_behind, c - 1));
    const std::uint64_t not_open = ~Window(open, here, c);
    const int stop = not_open != 0 ? __builtin_ctzll(not_open) : 64;  // the run ends here
    int found = forced != 0 ? __builtin_ctzll(forced) : 64;           // a jump point, if open
    if (goal_ahead && goal_column >= c && goal_column - c < 64) {
      const int g = goal_column - c;
      if (g < found) found = g;
    }
    if (found < stop) return c + found - column;
    if (stop < 64) return Get(c + stop, row, false) ? c + stop - column : 0;
  }
}

void RunBits::Update(const Costmap& costmap, bool costs_count) {
  if (costmap_ == &costmap && revision_ == costmap.Revision() && costs_count_ == costs_count)
    return;
  // Only live-layer updates since the last build: redo the cells they reached (and the ring
  // around them, whose openness looks at their neighbours).
  if (costmap_ == &costmap && costs_count_ == costs_count) {
    if (const auto box = costmap.ChangedSince(revision_)) {
      revision_ = costmap.Revision();
      if (box->x1 < box->x0) return;
      SetCells(std::max(0, box->x0 - 1), std::max(0, box->y0 - 1),
               std::min(width_ - 1, box->x1 + 1), std::min(height_ - 1, box->y1 + 1));
      return;
    }
  }
  costmap_ = &costmap;
  revision_ = costmap.Revision();
  costs_count_ = costs_count;
  width_ = costmap.Width();
  height_ = costmap.Height();
  east_.Reset(width_, height_);
  west_.Reset(width_, height_);
  south_.Reset(height_, width_);
  north_.Reset(height_, width_);
  SetCells(0, 0, width_ - 1, height_ - 1);
}

void RunBits::SetCells(int x0, int y0, int x1, int y1) {
  const std::uint8_t* cost = costmap_->Data();
  auto at = [&](int x, int y) -> std::uint8_t {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return kLethalCost;
    return cost[static_cast<std::size_t>(y) * width_ + x];
  };
  auto costly = [](std::uint8_t c) { return c != kFreeCost && c < kInscribedCost; };
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::uint8_t c = at(x, y);
      const bool traversable = c < kInscribedCost;
      bool is_open = traversable;
      if (traversable && costs_count_) {
        is_open = c == kFreeCost;
        for (int dy = -1; dy <= 1 && is_open; ++dy)
          for (int dx = -1; dx <= 1 && is_open; ++dx) is_open = !costly(at(x + dx, y + dy));
      }
      east_.Assign(x, y, traversable, is_open);
      west_.Assign(width_ - 1 - x, y, traversable, is_open);
      south_.Assign(y, x, traversable, is_open);
      north_.Assign(height_ - 1 - y, x, traversable, is_open);
    }
  }
}

int RunBits::Run(int x, int y, int dx, int dy, int goal_x, int goal_y) const {
  if (dx > 0) return east_.East(x, y, goal_x, goal_y);
  if (dx < 0) return west_.East(width_ - 1 - x, y, width_ - 1 - goal_x, goal_y);
  if (dy > 0) return south_.East(y, x, goal_y, goal_x);
  return north_.East(height_ - 1 - y, x, height_ - 1 - goal_y, goal_x);
}

}  // namespace holonav::nav
