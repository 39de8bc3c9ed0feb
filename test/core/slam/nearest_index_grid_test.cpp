// NearestIndexGrid (the nearest-point field's 2-byte index) reads exactly what an int32 tiled
// grid written the same way holds, through palette compaction, copies and clears.

#include "sparse_nav/core/slam/nearest_index_grid.hpp"

#include <gtest/gtest.h>

#include <random>

#include "sparse_nav/core/common/tiled_grid.hpp"

namespace sparse_nav::core {
namespace {

/// Every cell of [-lo, hi)^2 equal in both.
void expectSame(const NearestIndexGrid& g, const TiledGrid<std::int32_t>& ref, int lo, int hi) {
  for (int y = lo; y < hi; ++y)
    for (int x = lo; x < hi; ++x) ASSERT_EQ(g.atGlobal(x, y), ref.atGlobal(x, y)) << x << ", " << y;
}

TEST(NearestIndexGrid, ReadsWhatAnInt32GridHolds) {
  std::mt19937 rng(17);
  NearestIndexGrid g(0.05, 128);
  TiledGrid<std::int32_t> ref(0.05, -1, 128);
  // Cells across tile borders and negative coordinates; indices from a small and a large set,
  // so that one tile's palette fills up and is compacted many times.
  std::uniform_int_distribution<int> cell(-80, 79);
  std::uniform_int_distribution<int> few(-1, 20), many(0, 2'000'000);
  NearestIndexGrid::Cursor cursor(g);
  for (int step = 0; step < 400'000; ++step) {
    const int x = cell(rng), y = cell(rng);
    const int op = step % 7;
    const std::int32_t index = step % 3 == 0 ? many(rng) : few(rng);
    if (op < 4) {  // a disc-like run: one index into a few nearby cells
      for (int k = 0; k < 5; ++k) {
        const int cx = std::min(x + k, 79);
        ASSERT_EQ(cursor.get(cx, y), ref.atGlobal(cx, y));
        cursor.set(cx, y, index);
        ref.refGlobal(cx, y) = index;
      }
    } else {  // clearDisc / renameIndex: only where the cell holds `from`
      const std::int32_t from = ref.atGlobal(x, y) >= 0 && step % 2 ? ref.atGlobal(x, y) : few(rng);
      const std::int32_t to = op == 5 ? -1 : index;
      // A point's index, as the field renames and clears them (never from -1: whether an empty
      // cell would change depends on which tiles exist, and the tiles here are 32 cells, the
      // reference's 64).
      if (from >= 0) {
        g.replaceIfHolds(x, y, from, to);
        if (std::int32_t* r = ref.findGlobal(x, y); r && *r == from) *r = to;
      }
    }
    if (step % 50'000 == 0) expectSame(g, ref, -80, 80);
  }
  expectSame(g, ref, -80, 80);
  // [-80, 80)^2 in 32-cell tiles: -3 .. 2 both ways, every one written by 400 k random writes.
  EXPECT_EQ(g.tileCount(), 36u);
  // Far outside every tile: none.
  EXPECT_EQ(g.atGlobal(100'000, -100'000), -1);

  const NearestIndexGrid copy = g;  // NOLINT(performance-unnecessary-copy-initialization)
  expectSame(copy, ref, -80, 80);
  g.clear();
  EXPECT_TRUE(g.empty());
  EXPECT_EQ(g.atGlobal(0, 0), -1);
  expectSame(copy, ref, -80, 80);  // the copy owns its tiles
}

TEST(NearestIndexGrid, ACellsSlotSurvivesCompaction) {
  // One cell keeps an index while 100,000 others pass through its tile's other cells.
  NearestIndexGrid g(0.05, 0);
  NearestIndexGrid::Cursor cursor(g);
  cursor.set(3, 3, 424242);
  for (std::int32_t i = 0; i < 100'000; ++i) cursor.set(10 + i % 40, 20, i);
  EXPECT_EQ(g.atGlobal(3, 3), 424242);
  EXPECT_EQ(g.atGlobal(10 + 99'999 % 40, 20), 99'999);
  EXPECT_EQ(g.atGlobal(60, 60), -1);
  // The palettes stay bounded: 41 cells in use in two tiles (x 3 .. 49), so each palette is
  // compacted at kMinCompactAt entries (its capacity at most twice that).
  constexpr std::size_t kTileBytes = sizeof(NearestIndexGrid::Slot) * NearestIndexGrid::kTileCells;
  EXPECT_EQ(g.tileCount(), 2u);
  EXPECT_LT(g.memoryBytes(), 2 * (kTileBytes + 4 * 2 * NearestIndexGrid::kMinCompactAt) + 1024u);
}

}  // namespace
}  // namespace sparse_nav::core
