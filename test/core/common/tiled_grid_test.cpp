#include "sparse_nav/core/common/tiled_grid.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace sparse_nav::core {
namespace {

using Grid = TiledGrid<std::int32_t>;
constexpr int kT = Grid::kTileSize;

TEST(TiledGrid, ReadsOutsideEveryTileGiveTheEmptyValue) {
  Grid g(0.05, -1);
  EXPECT_TRUE(g.empty());
  EXPECT_EQ(g.atGlobal(0, 0), -1);
  EXPECT_EQ(g.atGlobal(-1000000, 1000000), -1);
  g.refGlobal(3, 4) = 7;
  EXPECT_FALSE(g.empty());
  EXPECT_EQ(g.atGlobal(3, 4), 7);
  EXPECT_EQ(g.atGlobal(4, 4), -1);       // same tile, not written
  EXPECT_EQ(g.atGlobal(3 + kT, 4), -1);  // the next tile, absent
  EXPECT_EQ(g.tile(1, 0), nullptr);
  EXPECT_EQ(g.atGlobal(-1, -1), -1);
}

TEST(TiledGrid, NegativeCoordinatesFloorToTheirTile) {
  Grid g(0.1, 0);
  g.refGlobal(-1, -1) = 5;  // the last cell of tile (-1, -1)
  EXPECT_EQ(Grid::tileOf(-1), -1);
  EXPECT_EQ(Grid::tileOf(-kT), -1);
  EXPECT_EQ(Grid::tileOf(-kT - 1), -2);
  ASSERT_NE(g.tile(-1, -1), nullptr);
  EXPECT_EQ(g.tile(-1, -1)[Grid::kTileCells - 1], 5);
  EXPECT_EQ(g.tile(0, 0), nullptr);
  EXPECT_EQ(g.atGlobal(0, 0), 0);
  EXPECT_EQ(g.atGlobal(-1, -1), 5);
  // World coordinates floor too: -0.05 m is cell -1 at 0.1 m.
  EXPECT_EQ(Grid::globalCell(-0.05, 10.0), -1);
  EXPECT_EQ(Grid::globalCell(0.05, 10.0), 0);
}

TEST(TiledGrid, MatchesADenseMapAcrossTileBoundaries) {
  Grid g(0.05, -1);
  std::map<std::pair<int, int>, std::int32_t> ref;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(-3 * kT, 3 * kT);
  for (int i = 0; i < 5000; ++i) {
    const int x = u(rng), y = u(rng);
    g.refGlobal(x, y) = i;
    ref[{x, y}] = i;
  }
  // Every cell of the box, and a margin beyond it, reads as written or empty.
  for (int y = -3 * kT - 5; y <= 3 * kT + 5; ++y)
    for (int x = -3 * kT - 5; x <= 3 * kT + 5; ++x) {
      const auto it = ref.find({x, y});
      ASSERT_EQ(g.atGlobal(x, y), it == ref.end() ? -1 : it->second) << x << " " << y;
    }
}

TEST(TiledGrid, ReadRowCrossesTilesAndGaps) {
  Grid g(0.05, -1);
  g.refGlobal(kT - 1, 2) = 1;                                           // end of tile 0
  g.refGlobal(kT, 2) = 2;                                               // start of tile 1
  g.refGlobal(3 * kT, 2) = 3;                                           // tile 3; tile 2 absent
  std::vector<std::int32_t> row(static_cast<std::size_t>(2 * kT + 2));  // to 3 kT
  g.readRow(kT - 1, 2, static_cast<int>(row.size()), row.data());
  EXPECT_EQ(row[0], 1);
  EXPECT_EQ(row[1], 2);
  for (std::size_t k = 2; k + 1 < row.size(); ++k) EXPECT_EQ(row[k], -1) << k;
  EXPECT_EQ(row.back(), 3);
}

// Negative coordinates: the tile ends are computed without shifting negative values (undefined
// behaviour in C++17, which UBSan reported from the relocalizer's pyramid).
TEST(TiledGrid, ReadRowAtNegativeCoordinates) {
  Grid g(0.05, -1);
  for (int x = -2 * kT - 3; x < kT; x += 7) g.refGlobal(x, -5) = x;
  std::vector<std::int32_t> row(static_cast<std::size_t>(3 * kT + 10));
  const int x0 = -2 * kT - 6;
  g.readRow(x0, -5, static_cast<int>(row.size()), row.data());
  for (std::size_t k = 0; k < row.size(); ++k)
    ASSERT_EQ(row[k], g.atGlobal(x0 + static_cast<int>(k), -5)) << k;
}

TEST(TiledGrid, MemoryCountsOnlyAllocatedTiles) {
  Grid g(0.05, -1);
  EXPECT_EQ(g.memoryBytes(), 0u);
  g.refGlobal(0, 0) = 1;
  const std::size_t one = g.memoryBytes();
  EXPECT_GE(one, Grid::kTileCells * sizeof(std::int32_t));
  g.refGlobal(kT - 1, kT - 1) = 1;  // same tile
  EXPECT_EQ(g.memoryBytes(), one);
  EXPECT_EQ(g.tileCount(), 1u);
  // Two cells 1000 tiles apart: two tiles, and a directory of one pointer per tile of their box.
  g.refGlobal(1000 * kT, 0) = 2;
  EXPECT_EQ(g.tileCount(), 2u);
  const std::size_t tiles = 2 * Grid::kTileCells * sizeof(std::int32_t);
  EXPECT_GE(g.memoryBytes(), tiles);
  // A dense grid over that box would hold 1001 tiles of cells (16 MB); the directory holds one
  // pointer per tile of the box, padded by 4 tiles (9 rows of at most 1013).
  EXPECT_LE(g.memoryBytes(), tiles + 9 * 1013 * sizeof(void*) + 1024);
  EXPECT_LT(g.memoryBytes(), 1001 * Grid::kTileCells * sizeof(std::int32_t) / 100);
  // Reads and writes that change nothing allocate nothing.
  EXPECT_EQ(g.atGlobal(500 * kT, 0), -1);
  EXPECT_EQ(g.findGlobal(500 * kT, 0), nullptr);
  EXPECT_EQ(g.tileCount(), 2u);
  g.clear();
  EXPECT_TRUE(g.empty());
  EXPECT_EQ(g.memoryBytes(), 0u);
}

TEST(TiledGrid, WriterCursorAndCopyAgreeWithThePlainAccess) {
  TiledGrid<std::uint8_t> a(0.1, 0), b(0.1, 0);
  TileWriter<std::uint8_t> w(b);
  for (int x = -200; x <= 200; ++x) {  // a diagonal line through many tiles, both signs
    a.refGlobal(x, x / 3) += 1;
    w.ref(x, x / 3) += 1;
  }
  for (int y = -100; y <= 100; ++y)
    for (int x = -210; x <= 210; ++x) ASSERT_EQ(a.atGlobal(x, y), b.atGlobal(x, y));
  TiledGrid<std::uint8_t> c = b;  // deep copy
  b.refGlobal(0, 0) = 9;
  EXPECT_EQ(c.atGlobal(0, 0), 1);
  EXPECT_EQ(c.tileCount(), b.tileCount());
}

TEST(TiledGrid, TheBoundingBoxViewGrowsLikeADenseGridAndAllocatesNothing) {
  TiledGrid<std::uint8_t> g(0.1, 0, 64);
  EXPECT_EQ(g.width(), 0);
  g.ensureGlobal(10, 20, 30, 40);
  EXPECT_EQ(g.minX(), 10 - 64);
  EXPECT_EQ(g.minY(), 20 - 64);
  EXPECT_EQ(g.width(), 21 + 128);
  EXPECT_EQ(g.height(), 21 + 128);
  EXPECT_TRUE(g.empty());          // a view, no tile
  g.ensureGlobal(11, 21, 29, 39);  // inside: unchanged
  EXPECT_EQ(g.width(), 21 + 128);
  g.ensureGlobal(10, 20, 500, 40);  // only the violated side grows, by max(64, width / 4)
  EXPECT_EQ(g.minX(), 10 - 64);
  EXPECT_EQ(g.minX() + g.width() - 1, 500 + std::max(64, 149 / 4));
  g.refGlobal(15, 25) = 3;
  EXPECT_EQ(g.at(15 - g.minX(), 25 - g.minY()), 3);
  EXPECT_EQ(g.cellX(1.55), 15 - g.minX());
}

}  // namespace
}  // namespace sparse_nav::core
