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
  // Level 0 only: the search's higher levels are built per search over its window (a
  // whole-map pyramid of them held ~26 MB on the campus log, allowedBlocks ~1/3 of a level).
  allowed_.push_back(std::move(mask));
}

bool ScorePyramid::allowed(int h, int x, int y) const {
  if (allowed_.empty()) return true;
  if (!inWindow(x + min_x_, y + min_y_)) return false;
  const int size = 1 << h;
  for (int v = y; v < std::min(y + size, height_); ++v)
    for (int u = x; u < std::min(x + size, width_); ++u)
      if (allowed_[0].atGlobal(u + min_x_, v + min_y_) != 0) return true;
  return false;
}

ScorePyramid::View ScorePyramid::allowedView() const {
  if (allowed_.empty()) return View();
  return View(allowed_[0], GridWindow{min_x_, min_y_, width_, height_});
}

AllowedBlocks ScorePyramid::allowedBlocks(int ox, int oy, int extent) const {
  AllowedBlocks out;
  if (allowed_.empty() || empty()) return out;
  out.levels_.resize(levels_.size());
  // The cells [0, span) from the lattice's corner hold the top level's blocks u in
  // [0, extent / 2^top], so every lower level's blocks beneath them (not only u <= extent / 2^h).
  const int top = levels();
  const long span = (static_cast<long>(extent >> top) + 1) << top;
  for (std::size_t h = 1; h < out.levels_.size(); ++h) {
    // The lattice blocks [ox + u 2^h, ox + (u + 1) 2^h) meeting [0, width) (and in y), u in
    // [0, span / 2^h): the others hold no allowed cell.
    AllowedBlocks::Level& l = out.levels_[h];
    const int size = 1 << h;
    const auto range = [&](int o, int w, int& u0, int& nu) {
      u0 = std::max(0, o >= 0 ? 0 : (-o) / size);  // the first block ending after cell 0
      if (o + (u0 + 1) * size <= 0) ++u0;
      const int u1 = static_cast<int>(
          std::min<long>(span / size - 1, w - 1 - o < 0 ? -1 : (w - 1 - o) / size));
      nu = std::max(0, u1 - u0 + 1);
    };
    range(ox, width_, l.u0, l.nu);
    range(oy, height_, l.v0, l.nv);
    if (l.nu == 0 || l.nv == 0) {
      l.nu = l.nv = 0;
      continue;
    }
    l.cells.assign(static_cast<std::size_t>(l.nu) * static_cast<std::size_t>(l.nv), 0);
    const auto set = [&l](int u, int v) {
      u -= l.u0;
      v -= l.v0;
      if (u >= 0 && v >= 0 && u < l.nu && v < l.nv)
        l.cells[static_cast<std::size_t>(v) * static_cast<std::size_t>(l.nu) +
                static_cast<std::size_t>(u)] = 1;
    };
    if (h == 1) {  // from the allowed base's cells inside level 1's blocks
      const int x0 = ox + 2 * l.u0, x1 = ox + 2 * (l.u0 + l.nu);  // local cells [x0, x1)
      const int y0 = oy + 2 * l.v0, y1 = oy + 2 * (l.v0 + l.nv);
      allowed_[0].forEachTile([&](int tx, int ty, const std::uint8_t* cells) {
        const int lx = tx * kTile - min_x_, ly = ty * kTile - min_y_;  // the tile's local corner
        if (lx >= x1 || ly >= y1 || lx + kTile <= x0 || ly + kTile <= y0) return;
        for (int yy = std::max(0, y0 - ly); yy < std::min(kTile, y1 - ly); ++yy)
          for (int xx = std::max(0, x0 - lx); xx < std::min(kTile, x1 - lx); ++xx)
            if (cells[cellIndex(xx, yy)] != 0) set((lx + xx - ox) >> 1, (ly + yy - oy) >> 1);
      });
    } else {  // the OR of the four blocks of the level below
      const AllowedBlocks::Level& p = out.levels_[h - 1];
      for (int v = 0; v < p.nv; ++v)
        for (int u = 0; u < p.nu; ++u)
          if (p.cells[static_cast<std::size_t>(v) * static_cast<std::size_t>(p.nu) +
                      static_cast<std::size_t>(u)] != 0)
            set((u + p.u0) >> 1, (v + p.v0) >> 1);
    }
  }
  return out;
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
