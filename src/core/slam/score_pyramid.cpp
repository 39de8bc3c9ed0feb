// The relocalizer's score pyramid (relocalizer.hpp), tiled like its base grid: a level-h tile
// exists only where a base tile's values reach (its own place and the 2^h cells below and to the
// left of it), so the pyramid follows the map, not its bounding box. Every value equals the one
// a dense pyramid over the same window gives: cells beyond the window's upper sides are 0 (the
// base has nothing there), and reads outside the window are 0 (ScorePyramid::at).
#include <algorithm>
#include <cmath>
#include <vector>

#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam/relocalizer.hpp"

namespace sparse_nav::core {
namespace {

using Grid = TiledGrid<std::uint8_t>;
constexpr int kTile = Grid::kTileSize;

/// The tiles (tx - a, ty - b) for a, b in [0, back] and every tile (tx, ty) of `g`, once each.
std::vector<Eigen::Vector2i> tilesReaching(const Grid& g, int back_x, int back_y) {
  std::vector<Eigen::Vector2i> out;
  g.forEachTile([&](int tx, int ty, const std::uint8_t*) {
    for (int b = 0; b <= back_y; ++b)
      for (int a = 0; a <= back_x; ++a) out.emplace_back(tx - a, ty - b);
  });
  const auto less = [](const Eigen::Vector2i& p, const Eigen::Vector2i& q) {
    return p.y() != q.y() ? p.y() < q.y() : p.x() < q.x();
  };
  std::sort(out.begin(), out.end(), less);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// Tiles reaching `g`'s tiles by up to `cells` cells on the lower sides (or both sides, `sym`).
std::vector<Eigen::Vector2i> tilesNear(const Grid& g, int cells_x, int cells_y, bool sym) {
  const int bx = (cells_x + kTile - 1) / kTile, by = (cells_y + kTile - 1) / kTile;
  std::vector<Eigen::Vector2i> out = tilesReaching(g, sym ? 2 * bx : bx, sym ? 2 * by : by);
  if (sym)
    for (auto& t : out) t += Eigen::Vector2i(bx, by);
  return out;
}

std::size_t cellIndex(int xx, int yy) {
  return static_cast<std::size_t>(yy) * kTile + static_cast<std::size_t>(xx);
}

/// Stores a computed tile when it holds anything (an all-zero tile reads the same as none).
void keep(Grid& out, int tx, int ty, const std::uint8_t* cells) {
  if (std::any_of(cells, cells + Grid::kTileCells, [](std::uint8_t v) { return v != 0; }))
    std::copy(cells, cells + Grid::kTileCells, out.tileForWrite(tx, ty));
}

}  // namespace

ScorePyramid::ScorePyramid(const TiledGrid<std::uint8_t>& base, int levels)
    : resolution_(base.resolution()) {
  if (base.empty()) return;
  const int pad = 1 << levels;
  min_x_ = base.minX() - pad;
  min_y_ = base.minY() - pad;
  width_ = base.width() + pad;
  height_ = base.height() + pad;
  lo_ = Eigen::Vector2d(base.originX(), base.originY());
  hi_ = lo_ + resolution_ * Eigen::Vector2d(base.width(), base.height());
  levels_.assign(static_cast<std::size_t>(levels) + 1, Grid(resolution_, 0, 0));
  levels_[0] = base;
  buildLevels(levels_, levels);
  clipToWindow(levels_);
}

ScorePyramid::ScorePyramid(const TiledGrid<std::uint8_t>& base, int levels,
                           const FreeSpaceGrid& free, double free_margin)
    : ScorePyramid(base, levels) {
  if (empty() || free_margin < 0.0 || free.grid().empty()) return;
  // Level 0: the cells observed free, at this pyramid's resolution (a cell is free when the
  // free-space grid saw its centre free), then grown by free_margin (a square: cheaper, and
  // the margin is a tolerance, not a measurement).
  const int r = static_cast<int>(std::ceil(free_margin / resolution_));
  Grid mask = allowedBase(free, r);
  if (mask.empty()) return;  // a map without free space: everywhere allowed
  allowed_.assign(levels_.size(), Grid(resolution_, 0, 0));
  allowed_[0] = std::move(mask);
  buildLevels(allowed_, static_cast<int>(levels_.size()) - 1);
  clipToWindow(allowed_);
}

void ScorePyramid::clipToWindow(Levels& levels) const {
  std::vector<Eigen::Vector2i>
      edge;  // the tiles not wholly inside the window (a box: two corners tell)
  for (Grid& g : levels) {
    edge.clear();
    g.forEachTile([&](int tx, int ty, const std::uint8_t*) {
      if (!inWindow(tx * kTile, ty * kTile) ||
          !inWindow(tx * kTile + kTile - 1, ty * kTile + kTile - 1))
        edge.emplace_back(tx, ty);
    });
    for (const Eigen::Vector2i& t : edge) {
      std::uint8_t* cells = g.tile(t.x(), t.y());
      for (int yy = 0; yy < kTile; ++yy)
        for (int xx = 0; xx < kTile; ++xx)
          if (!inWindow(t.x() * kTile + xx, t.y() * kTile + yy)) cells[cellIndex(xx, yy)] = 0;
    }
  }
}

std::vector<ScorePyramid::View> ScorePyramid::index(const Levels& levels) const {
  std::vector<View> out;
  out.reserve(levels.size());
  const GridWindow window{min_x_, min_y_, width_, height_};
  for (const Grid& g : levels) out.emplace_back(g, window);
  return out;
}

TiledGrid<std::uint8_t> ScorePyramid::allowedBase(const FreeSpaceGrid& free, int r) const {
  Grid mask(resolution_, 0, 0);
  {
    TileWriter<std::uint8_t> w(mask);
    const double fr = free.grid().resolution() * kTile;  // a free tile's edge (m)
    free.grid().forEachTile([&](int tx, int ty, const std::uint8_t*) {
      // The cells whose centre may lie in this free tile (a cell of slack each side).
      const int x0 = static_cast<int>(std::floor(tx * fr / resolution_)) - 1;
      const int y0 = static_cast<int>(std::floor(ty * fr / resolution_)) - 1;
      const int x1 = static_cast<int>(std::floor((tx + 1) * fr / resolution_)) + 1;
      const int y1 = static_cast<int>(std::floor((ty + 1) * fr / resolution_)) + 1;
      for (int y = std::max(y0, min_y_); y <= std::min(y1, min_y_ + height_ - 1); ++y)
        for (int x = std::max(x0, min_x_); x <= std::min(x1, min_x_ + width_ - 1); ++x)
          if (free.freeCount(Eigen::Vector2d((x + 0.5) * resolution_, (y + 0.5) * resolution_)) > 0)
            w.ref(x, y) = 1;
    });
  }
  if (mask.empty() || r <= 0) return mask;
  std::vector<std::uint8_t> cells(Grid::kTileCells), row(static_cast<std::size_t>(kTile + 2 * r));
  // Along x: a cell is set when a mask cell lies within r of it on its row (in the window).
  Grid grown(resolution_, 0, 0);
  for (const Eigen::Vector2i& t : tilesNear(mask, r, 0, true)) {
    for (int yy = 0; yy < kTile; ++yy) {
      const int gy = t.y() * kTile + yy, gx0 = t.x() * kTile;
      mask.readRow(gx0 - r, gy, kTile + 2 * r, row.data());
      int count = 0;  // set cells in row[x .. x + 2r], sliding
      for (int k = 0; k < 2 * r; ++k) count += row[static_cast<std::size_t>(k)];
      for (int xx = 0; xx < kTile; ++xx) {
        count += row[static_cast<std::size_t>(xx) + static_cast<std::size_t>(2 * r)];
        cells[cellIndex(xx, yy)] = count > 0 && inWindow(gx0 + xx, gy) ? 1 : 0;
        count -= row[static_cast<std::size_t>(xx)];
      }
    }
    keep(grown, t.x(), t.y(), cells.data());
  }
  // Along y, the same on the columns of the x pass.
  Grid out(resolution_, 0, 0);
  for (const Eigen::Vector2i& t : tilesNear(grown, 0, r, true)) {
    std::fill(cells.begin(), cells.end(), 0);
    for (int v = -r; v < kTile + r; ++v) {
      grown.readRow(t.x() * kTile, t.y() * kTile + v, kTile, row.data());
      for (int yy = std::max(0, v - r); yy <= std::min(kTile - 1, v + r); ++yy)
        for (int xx = 0; xx < kTile; ++xx)
          if (row[static_cast<std::size_t>(xx)] && inWindow(t.x() * kTile + xx, t.y() * kTile + yy))
            cells[cellIndex(xx, yy)] = 1;
    }
    keep(out, t.x(), t.y(), cells.data());
  }
  return out;
}

void ScorePyramid::buildLevels(Levels& out, int levels) const {
  std::vector<std::uint8_t> cells(Grid::kTileCells);
  for (int h = 1; h <= levels; ++h) {
    const int s = 1 << (h - 1);
    const Grid& prev = out[static_cast<std::size_t>(h) - 1];
    Grid& cur = out[static_cast<std::size_t>(h)];
    std::vector<std::uint8_t> a(static_cast<std::size_t>(kTile + s));
    std::vector<std::uint8_t> b(a.size());
    // Max over [x, x + 2^h) from two blocks of 2^(h-1), along x and y: a cell is non-zero only
    // within s cells below or left of a non-zero cell of the level below.
    for (const Eigen::Vector2i& t : tilesNear(prev, s, s, false)) {
      const int gx0 = t.x() * kTile, gy0 = t.y() * kTile;
      if (gx0 + kTile <= min_x_ || gy0 + kTile <= min_y_ || gx0 >= min_x_ + width_ ||
          gy0 >= min_y_ + height_)
        continue;  // outside the window: never read
      for (int yy = 0; yy < kTile; ++yy) {
        prev.readRow(gx0, gy0 + yy, kTile + s, a.data());
        prev.readRow(gx0, gy0 + yy + s, kTile + s, b.data());
        std::uint8_t* c = cells.data() + static_cast<std::size_t>(yy) * kTile;
        for (int xx = 0; xx < kTile; ++xx) {
          const auto x = static_cast<std::size_t>(xx);
          c[xx] = std::max(std::max(a[x], a[x + static_cast<std::size_t>(s)]),
                           std::max(b[x], b[x + static_cast<std::size_t>(s)]));
        }
      }
      keep(cur, t.x(), t.y(), cells.data());
    }
  }
}

double ScorePyramid::allowedShare() const {
  if (allowed_.empty()) return 1.0;
  std::size_t set = 0;  // the level-0 cells set, all inside the window
  allowed_[0].forEachTile([&](int, int, const std::uint8_t* cells) {
    set += static_cast<std::size_t>(std::count(cells, cells + Grid::kTileCells, 1));
  });
  const double n = static_cast<double>(width_) * static_cast<double>(height_);
  return n > 0.0 ? static_cast<double>(set) / n : 0.0;
}

std::size_t ScorePyramid::memoryBytes() const {
  std::size_t b = 0;
  for (const auto& l : levels_) b += l.memoryBytes();
  for (const auto& l : allowed_) b += l.memoryBytes();
  return b;
}

}  // namespace sparse_nav::core
