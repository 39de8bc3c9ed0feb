// Fixed-memory latency percentiles (latency_histogram.hpp).

#include "sparse_nav/core/common/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core {

void LatencyHistogram::add(double ms) {
  if (!std::isfinite(ms) || ms < 0.0) ms = 0.0;  // a clock that went back counts as 0
  int bin;
  if (ms < 10.0)
    bin = std::min(kFine - 1, static_cast<int>(ms * 1000.0));
  else if (ms < 10000.0)
    bin = kFine + std::min(kCoarse - 1, static_cast<int>(ms - 10.0));
  else
    bin = kFine + kCoarse;
  // Saturating: 4 G samples of one bin (13 years of scans at 10 Hz) stay counted as 4 G.
  if (bins_[static_cast<std::size_t>(bin)] != UINT32_MAX) ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  max_ = std::max(max_, ms);
}

void LatencyHistogram::clear() {
  bins_.fill(0);
  count_ = 0;
  max_ = 0.0;
}

double LatencyHistogram::quantile(double q) const {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const auto k = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    seen += bins_[b];
    if (seen > k) {
      const auto i = static_cast<int>(b);
      const double edge =
          i < kFine ? i / 1000.0 : (i < kFine + kCoarse ? 10.0 + (i - kFine) : 10000.0);
      return std::min(edge, max_);
    }
  }
  return max_;
}

}  // namespace sparse_nav::core
