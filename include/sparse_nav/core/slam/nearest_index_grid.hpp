#pragma once
// The nearest-point field's index (nearest_point_field.hpp): per cell, the index of the map point
// nearest to it (int32, -1 for none), in 2 bytes a cell instead of 4.
//
// Tiles of 32 x 32 cells (allocated only where a cell is written, a dense directory of tile
// pointers over the tiles' box: tile_directory.hpp). Smaller than TiledGrid's 64 x 64: the cells
// within the field's radius of a point fill 61 % of the 32-cell tiles that hold any of them, 49 %
// of the 64-cell ones (the campus log's map: 21.6 instead of 27.0 MB). A tile's cells hold 16-bit
// slots into the tile's own palette of point indices; slot 0 is -1 (no point), so a fresh tile is
// all zeros and a read is palette[cell] without a branch. A point index gets a slot when it is
// first written into the tile (the slot of the last index written is remembered: a disc writes one
// index many times). Slots of indices no cell holds any more (a cell taken by a nearer point, a
// cleared disc) are dropped when the palette has doubled since the last compaction: a tile has
// 1,024 cells, so at most 1,025 slots are in use, a palette never exceeds 2,050 entries and the
// 16-bit slot never overflows.
//
// Reads give exactly what an int32 grid written the same way would hold
// (nearest_index_grid_test compares the two under random writes).

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "sparse_nav/core/common/tile_directory.hpp"

namespace sparse_nav::core {

class NearestIndexGrid {
 public:
  static constexpr int kTileBits = 5;
  static constexpr int kTileSize = 1 << kTileBits;
  static constexpr int kTileMask = kTileSize - 1;
  static constexpr std::size_t kTileCells = std::size_t{kTileSize} * kTileSize;
  using Slot = std::uint16_t;

 private:
  struct Tile {
    std::vector<std::int32_t> palette{-1};  ///< slot -> point index; slot 0 = -1
    std::int32_t last_index = -1;           ///< the last index given a slot, and that slot
    Slot last_slot = 0;
    Slot compact_at = kMinCompactAt;  ///< <= 2 * (kTileCells + 1): slots fit 16 bits
    Slot cells[kTileCells] = {};
  };

 public:
  /// A palette is compacted when it reaches twice the slots kept by its last compaction, and
  /// at least this many (amortised: a compaction's scan of the cells per many new slots).
  static constexpr std::size_t kMinCompactAt = 64;

  /// `grow_margin_cells`: the bounding-box view's padding (see GridWindow::grow).
  NearestIndexGrid(double resolution, int grow_margin_cells)
      : resolution_(resolution), margin_(grow_margin_cells) {}
  NearestIndexGrid(const NearestIndexGrid& o) { *this = o; }
  NearestIndexGrid& operator=(const NearestIndexGrid& o) {
    if (this == &o) return *this;
    resolution_ = o.resolution_;
    margin_ = o.margin_;
    clear();
    window_ = o.window_;
    for (std::size_t k = 0; k < o.tiles_.size(); ++k) {
      Tile& t = tileForWrite(o.coords_[k].x(), o.coords_[k].y());
      std::copy(o.tiles_[k]->cells, o.tiles_[k]->cells + kTileCells, t.cells);
      t.palette = o.tiles_[k]->palette;
    }
    return *this;
  }
  NearestIndexGrid(NearestIndexGrid&&) noexcept = default;
  NearestIndexGrid& operator=(NearestIndexGrid&&) noexcept = default;
  ~NearestIndexGrid() = default;

  double resolution() const { return resolution_; }
  static int tileOf(int g) { return g >> kTileBits; }  // arithmetic shift: floor division
  static std::size_t offsetOf(int gx, int gy) {
    return (static_cast<std::size_t>(gy & kTileMask) << kTileBits) |
           static_cast<std::size_t>(gx & kTileMask);
  }

  /// The point index of global cell (gx, gy), -1 when none (or outside every tile).
  std::int32_t atGlobal(int gx, int gy) const {
    const Tile* t = tile(tileOf(gx), tileOf(gy));
    return t ? t->palette[t->cells[offsetOf(gx, gy)]] : -1;
  }

  bool empty() const { return tiles_.empty(); }
  std::size_t tileCount() const { return tiles_.size(); }
  /// Tiles (cells and palettes), their directory and the tile list.
  std::size_t memoryBytes() const {
    std::size_t n = coords_.capacity() * sizeof(Eigen::Vector2i) + dir_.memoryBytes();
    for (const auto& t : tiles_)
      n += sizeof(Tile) + sizeof(std::unique_ptr<Tile>) + t->palette.capacity() * sizeof(int);
    return n;
  }

  /// Writes to cells near each other (a disc), the tile and the last index's slot remembered.
  class Cursor {
   public:
    explicit Cursor(NearestIndexGrid& grid) : grid_(grid) {}
    /// The point index of (gx, gy), its tile allocated when absent.
    std::int32_t get(int gx, int gy) {
      Tile& t = load(gx, gy);
      return t.palette[t.cells[offsetOf(gx, gy)]];
    }
    void set(int gx, int gy, std::int32_t index) {
      Tile& t = load(gx, gy);
      t.cells[offsetOf(gx, gy)] = slotFor(t, index);
    }

   private:
    Tile& load(int gx, int gy) {
      const int tx = tileOf(gx), ty = tileOf(gy);
      if (tx != tx_ || ty != ty_) [[unlikely]] {
        tile_ = &grid_.tileForWrite(tx, ty);
        tx_ = tx;
        ty_ = ty;
      }
      return *tile_;
    }
    NearestIndexGrid& grid_;
    Tile* tile_ = nullptr;
    int tx_ = std::numeric_limits<int>::max(), ty_ = std::numeric_limits<int>::max();
  };

  /// Cell (gx, gy): when its tile exists and it holds `from`, it holds `to` afterwards (-1: none).
  /// Never allocates (an absent tile holds -1 everywhere).
  void replaceIfHolds(int gx, int gy, std::int32_t from, std::int32_t to) {
    Tile* t = tile(tileOf(gx), tileOf(gy));
    if (!t) return;
    Slot& cell = t->cells[offsetOf(gx, gy)];
    if (t->palette[cell] == from) cell = slotFor(*t, to);
  }

  /// The bounding-box view (as TiledGrid's); allocates nothing.
  void ensureGlobal(int gx0, int gy0, int gx1, int gy1) {
    window_.grow(gx0, gy0, gx1, gy1, margin_);
  }
  const GridWindow& window() const { return window_; }
  int width() const { return window_.width; }
  int height() const { return window_.height; }
  int minX() const { return window_.min_x; }
  int minY() const { return window_.min_y; }
  /// Read by cell local to the view.
  std::int32_t at(int lx, int ly) const { return atGlobal(lx + window_.min_x, ly + window_.min_y); }

  /// Drops every tile and the view, and releases their memory.
  void clear() {
    tiles_ = decltype(tiles_)();
    coords_ = decltype(coords_)();
    dir_.clear();
    window_ = GridWindow();
  }

 private:
  static Slot slotFor(Tile& t, std::int32_t index) {
    if (index < 0) return 0;
    if (index == t.last_index) return t.last_slot;
    if (t.palette.size() >= t.compact_at) compact(t);
    t.last_index = index;
    t.last_slot = static_cast<Slot>(t.palette.size());
    t.palette.push_back(index);
    return t.last_slot;
  }
  /// Drops the slots no cell holds, renumbering the cells' slots (slot 0 stays -1).
  static void compact(Tile& t) {
    std::vector<Slot> renamed(t.palette.size(), 0);
    std::vector<std::int32_t> kept{-1};
    for (Slot& c : t.cells) {
      if (c == 0) continue;
      if (renamed[c] == 0) {
        renamed[c] = static_cast<Slot>(kept.size());
        kept.push_back(t.palette[c]);
      }
      c = renamed[c];
    }
    t.compact_at = static_cast<Slot>(std::max(kMinCompactAt, 2 * kept.size()));
    t.palette = std::move(kept);
    t.last_index = -1;
    t.last_slot = 0;
  }

  const Tile* tile(int tx, int ty) const { return dir_.find(tx, ty); }
  Tile* tile(int tx, int ty) { return dir_.find(tx, ty); }
  Tile& tileForWrite(int tx, int ty) {
    if (Tile* t = tile(tx, ty)) return *t;
    tiles_.push_back(std::make_unique<Tile>());
    coords_.emplace_back(tx, ty);
    Tile* raw = tiles_.back().get();
    dir_.set(tx, ty, raw);
    return *raw;
  }

  double resolution_ = 1.0;
  int margin_ = 0;
  GridWindow window_;
  std::vector<std::unique_ptr<Tile>> tiles_;
  std::vector<Eigen::Vector2i> coords_;  ///< tile coordinates, by allocation
  TileDirectory<Tile> dir_;
};

}  // namespace sparse_nav::core
