#pragma once
// Summary statistics of per-scan times, as BENCHMARKS.md reports them.

#include <vector>

namespace sparse_nav::offline {

struct TimingSummary {
  double median = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0, mean = 0.0;
};

/// Percentiles by linear interpolation between order statistics (numpy's default), so that the
/// p99 of a short run does not simply equal the maximum. All zero for an empty input.
TimingSummary summarizeTimes(std::vector<double> values);

}  // namespace sparse_nav::offline
