#pragma once
// The index of a tiled grid (tiled_grid.hpp, nearest_index_grid.hpp): a dense directory of tile
// pointers over the tiles' bounding box, in tile coordinates, grown with padding like a dense
// grid. A lookup is one bounds test and one load, no hashing; the directory costs one pointer per
// tile of the box.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace sparse_nav::core {

/// An axis-aligned window of global cells that grows (with amortised padding) to cover boxes.
struct GridWindow {
  int min_x = 0, min_y = 0, width = 0, height = 0;
  bool empty() const { return width == 0 || height == 0; }
  bool contains(int gx0, int gy0, int gx1, int gy1) const {
    return !empty() && gx0 >= min_x && gy0 >= min_y && gx1 < min_x + width && gy1 < min_y + height;
  }
  /// Makes [gx0, gx1] x [gy0, gy1] inside: extends only the violated sides, by
  /// max(margin, a quarter of the current size) (margin 0: exactly to the box).
  void grow(int gx0, int gy0, int gx1, int gy1, int margin) {
    if (contains(gx0, gy0, gx1, gy1)) return;
    const int mx = margin > 0 ? std::max(margin, width / 4) : 0;
    const int my = margin > 0 ? std::max(margin, height / 4) : 0;
    int nx0 = gx0 - mx, ny0 = gy0 - my, nx1 = gx1 + mx, ny1 = gy1 + my;
    if (!empty()) {
      nx0 = gx0 < min_x ? nx0 : min_x;
      ny0 = gy0 < min_y ? ny0 : min_y;
      nx1 = gx1 >= min_x + width ? nx1 : min_x + width - 1;
      ny1 = gy1 >= min_y + height ? ny1 : min_y + height - 1;
    }
    min_x = nx0;
    min_y = ny0;
    width = nx1 - nx0 + 1;
    height = ny1 - ny0 + 1;
  }
};

/// Tile (tx, ty) -> P* (null: no tile). Does not own the tiles.
template <typename P>
class TileDirectory {
 public:
  P* find(int tx, int ty) const {
    const unsigned ux = static_cast<unsigned>(tx - x0_);
    const unsigned uy = static_cast<unsigned>(ty - y0_);
    if (ux >= static_cast<unsigned>(w_) || uy >= static_cast<unsigned>(h_)) return nullptr;
    return dir_[static_cast<std::size_t>(uy) * static_cast<std::size_t>(w_) + ux];
  }
  /// Tile (tx, ty) is p from now on (the directory grown to hold it, the grown sides padded by a
  /// quarter: amortised).
  void set(int tx, int ty, P* p) {
    grow(tx, ty);
    dir_[static_cast<std::size_t>(ty - y0_) * static_cast<std::size_t>(w_) +
         static_cast<std::size_t>(tx - x0_)] = p;
  }
  /// The directory's own memory (its pointers).
  std::size_t memoryBytes() const {
    return dir_.capacity() * sizeof(P*);  // NOLINT(bugprone-sizeof-expression): pointers meant
  }
  /// Forgets every tile and releases the directory.
  void clear() {
    dir_ = std::vector<P*>();
    x0_ = y0_ = w_ = h_ = 0;
  }

 private:
  void grow(int tx, int ty) {
    if (tx >= x0_ && ty >= y0_ && tx < x0_ + w_ && ty < y0_ + h_) return;
    GridWindow w{x0_, y0_, w_, h_};
    w.grow(tx, ty, tx, ty, 4);
    std::vector<P*> grown(static_cast<std::size_t>(w.width) * static_cast<std::size_t>(w.height),
                          nullptr);
    for (int y = 0; y < h_; ++y)
      std::copy(dir_.begin() + static_cast<std::ptrdiff_t>(y) * w_,
                dir_.begin() + static_cast<std::ptrdiff_t>(y + 1) * w_,
                grown.begin() + static_cast<std::ptrdiff_t>(y + y0_ - w.min_y) * w.width +
                    (x0_ - w.min_x));
    dir_.swap(grown);
    x0_ = w.min_x;
    y0_ = w.min_y;
    w_ = w.width;
    h_ = w.height;
  }

  std::vector<P*> dir_;  ///< w_ x h_ tile pointers, row-major from (x0_, y0_)
  int x0_ = 0, y0_ = 0, w_ = 0, h_ = 0;
};

}  // namespace sparse_nav::core
