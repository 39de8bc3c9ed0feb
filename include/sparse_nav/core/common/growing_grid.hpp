#pragma once
// A dense 2D grid over an axis-aligned window of the plane that grows (with padding) when a
// write falls outside it. Reads outside return a default value. Dense storage keeps a lookup
// at one multiply-add, which is what the scan matcher's inner loops need.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sparse_nav::core {

template <typename T>
class GrowingGrid {
 public:
  GrowingGrid(double resolution, T empty_value, int grow_margin_cells = 64)
      : resolution_(resolution),
        inv_resolution_(1.0 / resolution),
        empty_(empty_value),
        margin_(grow_margin_cells) {}

  double resolution() const { return resolution_; }
  /// Index of the cell holding world coordinate x (floor division).
  int cellX(double x) const { return static_cast<int>(std::floor(x * inv_resolution_)) - min_x_; }
  int cellY(double y) const { return static_cast<int>(std::floor(y * inv_resolution_)) - min_y_; }
  /// Global (origin-independent) cell coordinate.
  static int globalCell(double v, double inv_res) {
    return static_cast<int>(std::floor(v * inv_res));
  }

  int width() const { return width_; }
  int height() const { return height_; }
  /// Global cell coordinates of local cell (0, 0).
  int minX() const { return min_x_; }
  int minY() const { return min_y_; }
  /// World coordinates of the lower-left corner of local cell (0, 0).
  double originX() const { return min_x_ * resolution_; }
  double originY() const { return min_y_ * resolution_; }
  bool empty() const { return cells_.empty(); }

  bool inside(int lx, int ly) const { return lx >= 0 && ly >= 0 && lx < width_ && ly < height_; }
  /// Read by local cell index; outside the window gives the empty value.
  T at(int lx, int ly) const { return inside(lx, ly) ? cells_[index(lx, ly)] : empty_; }
  /// Read by global cell coordinates.
  T atGlobal(int gx, int gy) const { return at(gx - min_x_, gy - min_y_); }
  T& refGlobalUnchecked(int gx, int gy) { return cells_[index(gx - min_x_, gy - min_y_)]; }
  const T* data() const { return cells_.data(); }
  T* data() { return cells_.data(); }
  std::size_t index(int lx, int ly) const {
    return static_cast<std::size_t>(ly) * static_cast<std::size_t>(width_) + lx;
  }

  /// Makes sure global cells [gx0, gx1] x [gy0, gy1] are inside the window.
  void ensureGlobal(int gx0, int gy0, int gx1, int gy1) {
    if (!cells_.empty() && gx0 >= min_x_ && gy0 >= min_y_ && gx1 < min_x_ + width_ &&
        gy1 < min_y_ + height_)
      return;
    // Extend only the violated sides, by a margin proportional to the current size, so that
    // repeated growth is amortised.
    const int mx = margin_ > 0 ? std::max(margin_, width_ / 4) : 0;
    const int my = margin_ > 0 ? std::max(margin_, height_ / 4) : 0;
    int nx0 = gx0 - mx, ny0 = gy0 - my, nx1 = gx1 + mx, ny1 = gy1 + my;
    if (!cells_.empty()) {
      nx0 = gx0 < min_x_ ? nx0 : min_x_;
      ny0 = gy0 < min_y_ ? ny0 : min_y_;
      nx1 = gx1 >= min_x_ + width_ ? nx1 : min_x_ + width_ - 1;
      ny1 = gy1 >= min_y_ + height_ ? ny1 : min_y_ + height_ - 1;
    }
    const int nw = nx1 - nx0 + 1, nh = ny1 - ny0 + 1;
    std::vector<T> grown(static_cast<std::size_t>(nw) * nh, empty_);
    for (int y = 0; y < height_; ++y) {
      const int ty = y + min_y_ - ny0;
      std::copy(cells_.begin() + index(0, y), cells_.begin() + index(0, y) + width_,
                grown.begin() + static_cast<std::size_t>(ty) * nw + (min_x_ - nx0));
    }
    cells_.swap(grown);
    min_x_ = nx0;
    min_y_ = ny0;
    width_ = nw;
    height_ = nh;
  }

  /// Replaces the whole window (used when loading a saved grid).
  void assign(int min_x, int min_y, int width, int height, std::vector<T> cells) {
    min_x_ = min_x;
    min_y_ = min_y;
    width_ = width;
    height_ = height;
    cells_ = std::move(cells);
  }
  void clear() {
    cells_.clear();
    width_ = height_ = 0;
    min_x_ = min_y_ = 0;
  }
  std::size_t memoryBytes() const { return cells_.capacity() * sizeof(T); }

 private:
  double resolution_, inv_resolution_;
  T empty_;
  int margin_;
  int min_x_ = 0, min_y_ = 0, width_ = 0, height_ = 0;
  std::vector<T> cells_;
};

}  // namespace sparse_nav::core
