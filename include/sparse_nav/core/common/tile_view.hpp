#pragma once
// A read-only index of a TiledGrid's tiles over a window, for hot loops of scattered reads
// (the relocalizer's branch and bound: ~170 reads per node, each at a different place).
//
// TiledGrid::atGlobal branches twice per read (directory bounds, absent tile), and a cache of
// the last tile branches on every tile change, which scattered reads mispredict. Here every
// tile index is clamped into a directory whose absent tiles, and one extra column and row,
// point to a tile of empty cells: a read is two dependent loads and no branch, nearly the
// cost of a dense grid's read, while the memory is still that of the tiles (one pointer per
// tile of the window, 1/512 of a dense uint8 grid's cells, plus one empty tile).
//
// A read returns the grid's value for every cell of a tile that meets the window, and the
// empty value elsewhere. Cells of those tiles outside the window read as the grid has them
// (callers that need the window's exact edge keep the empty value there; ScorePyramid does).
// The view points into the grid's tiles: it is valid while the grid lives and gets no new
// tile; moving either keeps it valid (tiles and vectors keep their heap buffers), copying a
// view is not allowed (rebuild it on the copy of the grid).

#include <algorithm>
#include <cstddef>
#include <vector>

#include "sparse_nav/core/common/tiled_grid.hpp"

namespace sparse_nav::core {

template <typename T>
class FlatTileView {
 public:
  using Grid = TiledGrid<T>;
  FlatTileView() : empty_tile_(Grid::kTileCells, T{}), dir_(1, empty_tile_.data()) {}
  /// The tiles of `grid` meeting `window` (global cells); an empty window: every read empty.
  FlatTileView(const Grid& grid, const GridWindow& window)
      : empty_tile_(Grid::kTileCells, grid.emptyValue()) {
    if (!window.empty()) {
      tx0_ = Grid::tileOf(window.min_x);
      ty0_ = Grid::tileOf(window.min_y);
      w_ = static_cast<unsigned>(Grid::tileOf(window.min_x + window.width - 1) - tx0_ + 1);
      h_ = static_cast<unsigned>(Grid::tileOf(window.min_y + window.height - 1) - ty0_ + 1);
    }
    dir_.assign(static_cast<std::size_t>(w_ + 1) * (h_ + 1), empty_tile_.data());
    for (unsigned y = 0; y < h_; ++y)
      for (unsigned x = 0; x < w_; ++x)
        if (const T* t = grid.tile(tx0_ + static_cast<int>(x), ty0_ + static_cast<int>(y)))
          dir_[static_cast<std::size_t>(y) * (w_ + 1) + x] = t;
  }
  FlatTileView(const FlatTileView&) = delete;
  FlatTileView& operator=(const FlatTileView&) = delete;
  FlatTileView(FlatTileView&&) noexcept = default;
  FlatTileView& operator=(FlatTileView&&) noexcept = default;
  ~FlatTileView() = default;

  /// The cell at global (gx, gy); any int (an index left of or below the directory wraps to a
  /// large unsigned and is clamped to the empty column or row like one beyond it).
  T atGlobal(int gx, int gy) const { return dir_[row(gy) + column(gx)][Grid::offsetOf(gx, gy)]; }
  /// Adds the cells (gx, gy), (gx + d, gy), (gx, gy + d) and (gx + d, gy + d) to sums[0..3]:
  /// four reads for the price of about two (the four share their tile rows and columns; the
  /// relocalizer scores a block's four children at once). gx + d wraps rather than overflows.
  template <typename S>
  void add4(int gx, int gy, int d, S* sums) const {
    const int gx1 = static_cast<int>(static_cast<unsigned>(gx) + static_cast<unsigned>(d));
    const int gy1 = static_cast<int>(static_cast<unsigned>(gy) + static_cast<unsigned>(d));
    const std::size_t c0 = column(gx), c1 = column(gx1), r0 = row(gy), r1 = row(gy1);
    const std::size_t x0 = static_cast<std::size_t>(gx & Grid::kTileMask);
    const std::size_t x1 = static_cast<std::size_t>(gx1 & Grid::kTileMask);
    const std::size_t y0 = static_cast<std::size_t>(gy & Grid::kTileMask) << Grid::kTileBits;
    const std::size_t y1 = static_cast<std::size_t>(gy1 & Grid::kTileMask) << Grid::kTileBits;
    sums[0] += dir_[r0 + c0][y0 | x0];
    sums[1] += dir_[r0 + c1][y0 | x1];
    sums[2] += dir_[r1 + c0][y1 | x0];
    sums[3] += dir_[r1 + c1][y1 | x1];
  }
  /// The directory and the empty tile (the tiles are the grid's).
  std::size_t memoryBytes() const {
    return dir_.capacity() * sizeof(const T*) + empty_tile_.capacity() * sizeof(T);
  }

 private:
  /// The directory column of cell column gx, and the directory index of cell row gy's row.
  std::size_t column(int gx) const {
    return std::min(static_cast<unsigned>(Grid::tileOf(gx) - tx0_), w_);
  }
  std::size_t row(int gy) const {
    return static_cast<std::size_t>(std::min(static_cast<unsigned>(Grid::tileOf(gy) - ty0_), h_)) *
           (w_ + 1);
  }

  std::vector<T> empty_tile_;
  std::vector<const T*> dir_;  ///< (w_ + 1) x (h_ + 1); the last column and row: empty
  int tx0_ = 0, ty0_ = 0;
  unsigned w_ = 0, h_ = 0;
};

}  // namespace sparse_nav::core
