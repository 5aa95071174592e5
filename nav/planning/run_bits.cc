#include "planning/run_bits.h"

namespace holonav::nav {

void RunBits::Bits::Reset(int c, int r) {
  columns = c;
  rows = r;
  words_per_row = (c + 63) / 64 + 1;
  words.assign(static_cast<std::size_t>(r + 2) * words_per_row, 0);
}

std::uint64_t RunBits::Bits::Window(int row, int c) const {
  const std::uint64_t* w = &words[static_cast<std::size_t>(row + 1) * words_per_row + (c >> 6)];
  const int shift = c & 63;
  return shift == 0 ? w[0] : (w[0] >> shift) | (w[1] << (64 - shift));
}

int RunBits::Bits::East(int column, int row, int goal_column, int goal_row) const {
  const bool goal_ahead = goal_row == row && goal_column > column;
  for (int c = column + 1;; c += 64) {
    if (c >= columns) return 0;  // off the map (the blank word is read below, never past it)
    const std::uint64_t blocked = ~Window(row, c);
    // A side cell free where the one behind it (a column back) is blocked.
    const std::uint64_t forced = (Window(row - 1, c) & ~Window(row - 1, c - 1)) |
                                 (Window(row + 1, c) & ~Window(row + 1, c - 1));
    int stop = 64;  // the first blocked bit: the run ends before it
    if (blocked != 0) stop = __builtin_ctzll(blocked);
    int found = forced != 0 ? __builtin_ctzll(forced) : 64;  // a jump point here, if free
    if (goal_ahead && goal_column >= c && goal_column - c < 64) {
      const int g = goal_column - c;
      if (g < found) found = g;
    }
    if (found < stop) return c + found - column;
    if (stop < 64) return 0;
  }
}

void RunBits::Update(const Costmap& costmap) {
  if (costmap_ == &costmap && revision_ == costmap.Revision()) return;
  costmap_ = &costmap;
  revision_ = costmap.Revision();
  width_ = costmap.Width();
  height_ = costmap.Height();
  east_.Reset(width_, height_);
  west_.Reset(width_, height_);
  south_.Reset(height_, width_);
  north_.Reset(height_, width_);
  const std::uint8_t* cost = costmap.Data();
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      if (cost[static_cast<std::size_t>(y) * width_ + x] >= kInscribedCost) continue;
      east_.Set(x, y);
      west_.Set(width_ - 1 - x, y);
      south_.Set(y, x);
      north_.Set(height_ - 1 - y, x);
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
