// TileDirectory (the tiled grids' index): what was set is found, at negative and far tile
// coordinates, through the directory's growth; nothing else is; clear() forgets all.
#include "sparse_nav/core/common/tile_directory.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <utility>

namespace sparse_nav::core {
namespace {

TEST(TileDirectory, FindsWhatWasSetThroughGrowth) {
  TileDirectory<int> dir;
  EXPECT_EQ(dir.find(0, 0), nullptr);
  EXPECT_EQ(dir.memoryBytes(), 0u);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> near(-40, 40);
  std::map<std::pair<int, int>, int> want;
  int values[600];
  for (int k = 0; k < 600; ++k) {
    // Mostly near the origin, a few far out (the box grows in jumps, on every side).
    const int tx = k % 50 == 0 ? 300 * (k % 3 - 1) : near(rng);
    const int ty = k % 70 == 0 ? -200 : near(rng);
    values[k] = k;
    dir.set(tx, ty, &values[k]);
    want[{tx, ty}] = k;
    if (k % 100 == 0) {
      for (const auto& [t, v] : want) {
        ASSERT_EQ(dir.find(t.first, t.second), &values[v]);
      }
    }
  }
  int absent = 0;
  for (int ty = -45; ty <= 45; ++ty)
    for (int tx = -45; tx <= 45; ++tx) {
      const auto it = want.find({tx, ty});
      if (it == want.end()) {
        ASSERT_EQ(dir.find(tx, ty), nullptr) << tx << ", " << ty;
        ++absent;
      } else {
        ASSERT_EQ(dir.find(tx, ty), &values[it->second]) << tx << ", " << ty;
      }
    }
  EXPECT_GT(absent, 1000);
  EXPECT_EQ(dir.find(2'000'000'000, -2'000'000'000), nullptr);  // no overflow far outside
  EXPECT_GT(dir.memoryBytes(), 0u);
  dir.clear();
  EXPECT_EQ(dir.memoryBytes(), 0u);
  EXPECT_EQ(dir.find(0, 0), nullptr);
  dir.set(-3, 7, &values[1]);
  EXPECT_EQ(dir.find(-3, 7), &values[1]);
  EXPECT_EQ(dir.find(-3, 6), nullptr);
}

}  // namespace
}  // namespace sparse_nav::core
