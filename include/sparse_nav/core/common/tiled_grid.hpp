#pragma once
// A sparse 2D grid of the plane: square tiles of kTileSize x kTileSize cells, allocated only
// where a cell is written. Reads outside every tile return the default value. Memory follows the
// cells written (the area a laser observed, the discs around map points), not their bounding box.
//
// Index: a dense directory of tile pointers over the tiles' bounding box (tile_directory.hpp, in
// tiles, grown with padding like a dense grid). A read is then two dependent loads (directory,
// cell) with no hashing; the directory costs one pointer per 64 x 64 cells of the box, 1/512 of a
// dense uint8 grid's cells, and is counted in memoryBytes().
//
// The bounding-box view (minX, minY, width, height): the window a dense grid would have had,
// grown by ensureGlobal() with the same amortised padding. It allocates nothing; writers that
// need a dense window (the map file's free grid, the planner's free mask, the relocalizer's
// search extent) read it so that their output does not change with the storage.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "sparse_nav/core/common/tile_directory.hpp"

namespace sparse_nav::core {

template <typename T>
class TiledGrid {
 public:
  static constexpr int kTileBits = 6;
  static constexpr int kTileSize = 1 << kTileBits;
  static constexpr int kTileMask = kTileSize - 1;
  static constexpr std::size_t kTileCells = std::size_t{kTileSize} * kTileSize;

  /// `grow_margin_cells`: the bounding-box view's padding (see GridWindow::grow).
  TiledGrid(double resolution, T empty_value, int grow_margin_cells = 64)
      : resolution_(resolution),
        inv_resolution_(1.0 / resolution),
        empty_(empty_value),
        margin_(grow_margin_cells) {}
  TiledGrid(const TiledGrid& o) { *this = o; }
  TiledGrid& operator=(const TiledGrid& o) {
    if (this == &o) return *this;
    resolution_ = o.resolution_;
    inv_resolution_ = o.inv_resolution_;
    empty_ = o.empty_;
    margin_ = o.margin_;
    window_ = o.window_;
    clear();
    for (std::size_t k = 0; k < o.tiles_.size(); ++k)
      std::copy(o.tiles_[k].get(), o.tiles_[k].get() + kTileCells,
                tileForWrite(o.coords_[k].x(), o.coords_[k].y()));
    return *this;
  }
  TiledGrid(TiledGrid&&) noexcept = default;
  TiledGrid& operator=(TiledGrid&&) noexcept = default;
  ~TiledGrid() = default;

  double resolution() const { return resolution_; }
  T emptyValue() const { return empty_; }
  /// Global (origin-independent) cell coordinate of world coordinate v (floor division).
  static int globalCell(double v, double inv_res) {
    return static_cast<int>(std::floor(v * inv_res));
  }
  static int tileOf(int g) { return g >> kTileBits; }  // arithmetic shift: floor division
  static std::size_t offsetOf(int gx, int gy) {
    return (static_cast<std::size_t>(gy & kTileMask) << kTileBits) |
           static_cast<std::size_t>(gx & kTileMask);
  }

  /// No tile allocated (nothing written).
  bool empty() const { return tiles_.empty(); }
  std::size_t tileCount() const { return tiles_.size(); }
  /// Tiles, their directory and the tile list.
  std::size_t memoryBytes() const {
    return tiles_.size() * (kTileCells * sizeof(T) + sizeof(std::unique_ptr<T[]>)) +
           coords_.capacity() * sizeof(Eigen::Vector2i) + dir_.memoryBytes();
  }

  /// The tile (tx, ty)'s cells (row-major, kTileSize per row), or null when not allocated.
  const T* tile(int tx, int ty) const { return dir_.find(tx, ty); }
  T* tile(int tx, int ty) { return dir_.find(tx, ty); }
  /// The tile (tx, ty), allocated (filled with the empty value) when absent.
  T* tileForWrite(int tx, int ty) {
    if (T* t = tile(tx, ty)) return t;
    return allocate(tx, ty);
  }

  /// Read by global cell coordinates; the empty value outside every tile.
  T atGlobal(int gx, int gy) const {
    const T* t = tile(tileOf(gx), tileOf(gy));
    return t ? t[offsetOf(gx, gy)] : empty_;
  }
  /// Reference to a global cell, its tile allocated when absent.
  T& refGlobal(int gx, int gy) { return tileForWrite(tileOf(gx), tileOf(gy))[offsetOf(gx, gy)]; }
  /// Pointer to a global cell when its tile exists, else null (changes that would leave an
  /// absent cell at the empty value need no tile).
  T* findGlobal(int gx, int gy) {
    T* t = tile(tileOf(gx), tileOf(gy));
    return t ? t + offsetOf(gx, gy) : nullptr;
  }

  /// Copies the n cells (gx0 .. gx0 + n - 1, gy) into out (the empty value where no tile).
  void readRow(int gx0, int gy, int n, T* out) const {
    const int ty = tileOf(gy);
    const std::size_t row = static_cast<std::size_t>(gy & kTileMask) << kTileBits;
    int x = gx0;
    const int end = gx0 + n;
    while (x < end) {
      const int tx = tileOf(x);
      const int stop = std::min(end, (tx + 1) * kTileSize);
      const T* t = tile(tx, ty);
      if (t)
        std::copy(t + row + (x & kTileMask), t + row + (x & kTileMask) + (stop - x), out);
      else
        std::fill(out, out + (stop - x), empty_);
      out += stop - x;
      x = stop;
    }
  }

  /// Calls f(tx, ty, cells) for every allocated tile, in allocation order.
  template <typename F>
  void forEachTile(F&& f) const {
    for (std::size_t k = 0; k < tiles_.size(); ++k)
      f(coords_[k].x(), coords_[k].y(), static_cast<const T*>(tiles_[k].get()));
  }

  /// The bounding-box view (see the file comment); allocates nothing.
  void ensureGlobal(int gx0, int gy0, int gx1, int gy1) {
    window_.grow(gx0, gy0, gx1, gy1, margin_);
  }
  const GridWindow& window() const { return window_; }
  void setWindow(const GridWindow& w) { window_ = w; }
  int width() const { return window_.width; }
  int height() const { return window_.height; }
  int minX() const { return window_.min_x; }
  int minY() const { return window_.min_y; }
  double originX() const { return window_.min_x * resolution_; }
  double originY() const { return window_.min_y * resolution_; }
  /// Cell of world coordinate x / y, local to the view (its (0, 0) is (minX, minY)).
  int cellX(double x) const { return globalCell(x, inv_resolution_) - window_.min_x; }
  int cellY(double y) const { return globalCell(y, inv_resolution_) - window_.min_y; }
  /// Read by cell local to the view.
  T at(int lx, int ly) const { return atGlobal(lx + window_.min_x, ly + window_.min_y); }

  /// Drops every tile and the view, and releases their memory.
  void clear() {
    tiles_ = decltype(tiles_)();
    coords_ = decltype(coords_)();
    dir_.clear();
    window_ = GridWindow();
  }

 private:
  T* allocate(int tx, int ty) {
    std::unique_ptr<T[]> cells(new T[kTileCells]);
    std::fill(cells.get(), cells.get() + kTileCells, empty_);
    T* raw = cells.get();
    tiles_.push_back(std::move(cells));
    coords_.emplace_back(tx, ty);
    dir_.set(tx, ty, raw);
    return raw;
  }

  double resolution_ = 1.0, inv_resolution_ = 1.0;
  T empty_{};
  int margin_ = 0;
  GridWindow window_;
  std::vector<std::unique_ptr<T[]>> tiles_;
  std::vector<Eigen::Vector2i> coords_;  ///< tile coordinates, by allocation
  TileDirectory<T> dir_;
};

/// A write cursor: remembers the last tile, so that runs of nearby writes (a ray, a disc) look
/// the directory up once per tile, not per cell.
template <typename T>
class TileWriter {
 public:
  explicit TileWriter(TiledGrid<T>& grid) : grid_(grid) {}
  /// The fast path is small enough to inline into a ray's or a disc's loop; a new tile is the
  /// out-of-line case.
  T& ref(int gx, int gy) {
    const int tx = TiledGrid<T>::tileOf(gx), ty = TiledGrid<T>::tileOf(gy);
    if (tx != tx_ || ty != ty_) [[unlikely]]
      load(tx, ty);
    return tile_[TiledGrid<T>::offsetOf(gx, gy)];
  }

 private:
  [[gnu::noinline]] void load(int tx, int ty) {
    tile_ = grid_.tileForWrite(tx, ty);
    tx_ = tx;
    ty_ = ty;
  }

  TiledGrid<T>& grid_;
  T* tile_ = nullptr;
  // No tile yet: a tile coordinate no cell has (cells are ints, tiles are cells >> kTileBits).
  int tx_ = std::numeric_limits<int>::max(), ty_ = std::numeric_limits<int>::max();
};

}  // namespace sparse_nav::core
