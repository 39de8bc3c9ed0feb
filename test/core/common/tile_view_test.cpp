#include "sparse_nav/core/common/tile_view.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <utility>

namespace sparse_nav::core {
namespace {

using Grid = TiledGrid<std::int32_t>;
using View = FlatTileView<std::int32_t>;
constexpr int kT = Grid::kTileSize;

/// Tiles scattered on both sides of 0, with gaps between them.
Grid scattered() {
  Grid g(0.1, -7);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(-5 * kT, 5 * kT);
  for (int k = 0; k < 300; ++k) g.refGlobal(u(rng), u(rng)) = k;
  return g;
}

bool tileMeets(const GridWindow& w, int gx, int gy) {
  const int tx = Grid::tileOf(gx), ty = Grid::tileOf(gy);
  return tx >= Grid::tileOf(w.min_x) && ty >= Grid::tileOf(w.min_y) &&
         tx <= Grid::tileOf(w.min_x + w.width - 1) && ty <= Grid::tileOf(w.min_y + w.height - 1);
}

TEST(FlatTileView, ReadsTheGridInTheWindowsTilesAndTheEmptyValueElsewhere) {
  const Grid g = scattered();
  // A window whose edges cut tiles, smaller than the tiles' box on every side.
  const GridWindow w{-3 * kT + 5, -4 * kT - 9, 6 * kT + 3, 7 * kT + 30};
  const View v(g, w);
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> u(-7 * kT, 7 * kT);
  int inside = 0, written = 0;
  for (int k = 0; k < 200000; ++k) {
    const int x = u(rng), y = u(rng);
    const bool in = tileMeets(w, x, y);
    ASSERT_EQ(v.atGlobal(x, y), in ? g.atGlobal(x, y) : -7) << x << " " << y;
    inside += in;
    written += in && g.atGlobal(x, y) != -7;
  }
  EXPECT_GT(inside, 50000);  // both cases were looked at
  EXPECT_GT(written, 10);    // and written cells among them
  // Every written cell of the window's tiles.
  g.forEachTile([&](int tx, int ty, const std::int32_t* cells) {
    for (int c = 0; c < static_cast<int>(Grid::kTileCells); ++c) {
      const int x = tx * kT + c % kT, y = ty * kT + c / kT;
      if (tileMeets(w, x, y)) {
        ASSERT_EQ(v.atGlobal(x, y), cells[c]);
      }
    }
  });
}

TEST(FlatTileView, ExtremeIndicesAndEmptyInputsReadEmpty) {
  const Grid g = scattered();
  const View v(g, GridWindow{-5 * kT, -5 * kT, 11 * kT, 11 * kT});
  constexpr int lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  for (const auto& [x, y] : {std::pair{lo, 0},
                             {hi, 0},
                             {0, lo},
                             {0, hi},
                             {lo, lo},
                             {hi, hi},
                             std::pair{-5 * kT - 1, 0},
                             {6 * kT, 0},
                             {0, 6 * kT}})
    EXPECT_EQ(v.atGlobal(x, y), -7) << x << " " << y;
  const View none(g, GridWindow{});  // an empty window: nothing
  EXPECT_EQ(none.atGlobal(g.minX(), g.minY()), -7);
  const View blank(Grid(0.1, 4), GridWindow{0, 0, 100, 100});  // a grid without tiles
  EXPECT_EQ(blank.atGlobal(10, 10), 4);
  const FlatTileView<std::uint8_t> dflt;
  EXPECT_EQ(dflt.atGlobal(0, 0), 0);
  EXPECT_EQ(dflt.atGlobal(lo, hi), 0);
}

TEST(FlatTileView, MovingKeepsTheViewValid) {
  Grid g = scattered();
  View v(g, GridWindow{-5 * kT, -5 * kT, 11 * kT, 11 * kT});
  const Grid moved_grid = std::move(g);
  const View moved = std::move(v);
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> u(-5 * kT, 6 * kT - 1);
  for (int k = 0; k < 20000; ++k) {
    const int x = u(rng), y = u(rng);
    ASSERT_EQ(moved.atGlobal(x, y), moved_grid.atGlobal(x, y));
  }
  EXPECT_GT(moved.memoryBytes(), 0u);
}

TEST(FlatTileView, Add4IsFourReads) {
  const Grid g = scattered();
  const View v(g, GridWindow{-3 * kT + 5, -4 * kT - 9, 6 * kT + 3, 7 * kT + 30});
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> u(-7 * kT, 7 * kT), ud(0, 2 * kT);
  long nonempty = 0;
  for (int k = 0; k < 100000; ++k) {
    const int x = u(rng), y = u(rng), d = k % 3 == 0 ? ud(rng) : 1 << (k % 7);
    long sums[4] = {1, 2, 3, 4};
    v.add4(x, y, d, sums);
    const std::int32_t want[4] = {v.atGlobal(x, y), v.atGlobal(x + d, y), v.atGlobal(x, y + d),
                                  v.atGlobal(x + d, y + d)};
    for (int q = 0; q < 4; ++q) {
      ASSERT_EQ(sums[q], q + 1 + want[q]) << x << " " << y << " " << d << " " << q;
      nonempty += want[q] != -7;
    }
  }
  EXPECT_GT(nonempty, 50);
  constexpr int hi = std::numeric_limits<int>::max();
  long sums[4] = {0, 0, 0, 0};
  v.add4(hi, hi, 64, sums);  // wraps to the far negative side: empty, no overflow
  for (const long s : sums) EXPECT_EQ(s, -7);
}

}  // namespace
}  // namespace sparse_nav::core
