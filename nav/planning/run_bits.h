#pragma once
// Straight runs of Jump Point Search, 64 cells at a time (the block-based scan of Harabor and
// Grastien, "Improving Jump Point Search", ICAPS 2014). The traversable cells are kept as bits
// four times, turned so that every one of the four straight directions is a run "east" (+x)
// along a row of bits: as is (east), mirrored in x (west), transposed (+y), transposed and
// mirrored (-y). A run tests a word of cells per step for a blocked cell and for a forced
// neighbour instead of one cell per step.
//
// Where cell costs count (a cost-aware plan), runs pass only through "open" cells: cost 0 with
// no neighbour of a cost between 0 and inscribed. Among those every step of a length costs the
// same, which is what jump points need. A run ends at the first cell that is not open: a
// jump point when it is traversable (the search expands it and its costly neighbours one by
// one, as A*), nothing when it is blocked. Where costs do not count, open = traversable.

#include <cstdint>
#include <vector>

#include "costmap/costmap.h"

namespace holonav::nav {

class RunBits {
 public:
  /// Traversable: cost below inscribed; open: see above (costs_count false: = traversable).
  /// Rebuilt when the costmap's revision or costs_count changes: only the cells a live-layer
  /// update reached (Costmap::ChangedSince) when that is all that changed.
  void Update(const Costmap& costmap, bool costs_count);
  /// The runs may pass through this cell (inside the map).
  bool Open(int x, int y) const { return east_.Get(x, y, true); }

  /// The run from cell (x, y) in the straight direction (dx, dy) (one of them 0, the other
  /// +-1), without corner cutting: the number of steps to its jump point (the goal, the first
  /// cell with a forced neighbour: a side cell traversable and the one behind it blocked, or
  /// the first traversable cell that is not open), or 0 when the run hits a blocked cell or the
  /// map's edge first. Same answer as stepping cell by cell; (x, y) itself is not tested.
  int Run(int x, int y, int dx, int dy, int goal_x, int goal_y) const;

 private:
  // One orientation: rows of 64-bit words, bit b of word k is column 64 k + b; a blank row
  // above and below and a blank word at each row's end, so the cells around the map read as
  // blocked without bounds checks.
  struct Bits {
    int columns = 0, rows = 0, words_per_row = 0;
    std::vector<std::uint64_t> traversable, open;  ///< the two sets, laid out alike
    void Reset(int columns, int rows);
    std::size_t Word(int column, int row) const {
      return static_cast<std::size_t>(row + 1) * words_per_row + (column >> 6);
    }
    void Assign(int column, int row, bool is_traversable, bool is_open) {
      const std::uint64_t bit = std::uint64_t{1} << (column & 63);
      const std::size_t w = Word(column, row);
      traversable[w] = is_traversable ? traversable[w] | bit : traversable[w] & ~bit;
      open[w] = is_open ? open[w] | bit : open[w] & ~bit;
    }
    bool Get(int column, int row, bool of_open) const {
      return ((of_open ? open : traversable)[Word(column, row)] >> (column & 63)) & 1;
    }
    /// Columns c .. c + 63 of a row of `bits` (word = Word(c, row)), bit 0 = column c; c >= 0.
    static std::uint64_t Window(const std::vector<std::uint64_t>& bits, std::size_t word, int c);
    /// The run east from (column, row), as Run.
    int East(int column, int row, int goal_column, int goal_row) const;
  };

  /// Recomputes the bits of the cells in the inclusive box.
  void SetCells(int x0, int y0, int x1, int y1);

  std::uint64_t revision_ = ~std::uint64_t{0};
  bool costs_count_ = false;
  const Costmap* costmap_ = nullptr;
  int width_ = 0, height_ = 0;
  Bits east_, west_, south_, north_;  ///< +x, -x, +y, -y as runs east
};

}  // namespace holonav::nav
