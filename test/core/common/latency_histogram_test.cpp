// Fixed-memory latency percentiles against a sorted vector of the same samples.
#include "sparse_nav/core/common/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sparse_nav::core {
namespace {

TEST(LatencyHistogram, EmptyIsZero) {
  const LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.quantile(0.5), 0.0);
  EXPECT_EQ(h.max(), 0.0);
}

TEST(LatencyHistogram, PercentilesWithinOneBinOfTheSortedSamples) {
  std::mt19937 rng(3);
  std::lognormal_distribution<double> ms(-1.0, 1.2);  // mostly 0.1-2 ms, a tail to 100+ ms
  std::vector<double> all;
  LatencyHistogram h;
  for (int i = 0; i < 200000; ++i) {
    const double v = ms(rng);
    all.push_back(v);
    h.add(v);
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(h.count(), all.size());
  EXPECT_DOUBLE_EQ(h.max(), all.back());
  for (const double q : {0.0, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const double exact = all[static_cast<std::size_t>(q * static_cast<double>(all.size() - 1))];
    const double bin = exact < 10.0 ? 0.001 : 1.0;
    EXPECT_LE(h.quantile(q), exact) << q;
    EXPECT_GT(h.quantile(q), exact - bin) << q;
  }
}

TEST(LatencyHistogram, BadSamplesAndHugeOnesAreCounted) {
  LatencyHistogram h;
  h.add(std::numeric_limits<double>::quiet_NaN());
  h.add(-3.0);
  h.add(50000.0);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.quantile(0.0), 0.0);
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 10000.0);  // the overflow bin's edge
  EXPECT_DOUBLE_EQ(h.max(), 50000.0);
  h.clear();
  EXPECT_EQ(h.count(), 0u);
}

}  // namespace
}  // namespace sparse_nav::core
