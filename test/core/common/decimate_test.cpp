#include "sparse_nav/core/common/decimate.hpp"

#include <gtest/gtest.h>

namespace sparse_nav::core {
namespace {

TEST(DecimatedIndices, AllWhenShortEnough) {
  EXPECT_EQ(decimatedIndices(3, 5), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(decimatedIndices(5, 5), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(decimatedIndices(0, 5).empty());
  EXPECT_TRUE(decimatedIndices(5, 0).empty());
}

TEST(DecimatedIndices, BoundedEvenAndEndsWithTheLast) {
  EXPECT_EQ(decimatedIndices(10, 4), (std::vector<std::size_t>{0, 3, 6, 9}));  // every 3rd
  EXPECT_EQ(decimatedIndices(6, 1), (std::vector<std::size_t>{5}));
  for (std::size_t n : {7u, 100u, 1001u, 123457u})
    for (std::size_t max : {2u, 3u, 10u, 999u}) {
      const std::vector<std::size_t> idx = decimatedIndices(n, max);
      ASSERT_FALSE(idx.empty());
      EXPECT_LE(idx.size(), max) << n << " " << max;
      EXPECT_GE(idx.size() * 2, std::min(n, max)) << "not more than halved below the bound";
      EXPECT_EQ(idx.back(), n - 1);
      for (std::size_t i = 1; i < idx.size(); ++i) EXPECT_EQ(idx[i] - idx[i - 1], idx[1] - idx[0]);
    }
}

}  // namespace
}  // namespace sparse_nav::core
