#pragma once
// Percentiles of a latency that is measured for ever (a nodelet's callback time), in fixed
// memory: 1 us bins below 10 ms, 1 ms bins up to 10 s, one bin beyond; the maximum exactly.
// A percentile is the lower edge of the bin that holds it, so it is at most one bin (1 us below
// 10 ms) below the sorted sample's value. 80 kB whatever the run's length, where a vector of
// every sample grew by 4-8 bytes a scan (the soak, issue 17).

#include <array>
#include <cstddef>
#include <cstdint>

namespace sparse_nav::core {

class LatencyHistogram {
 public:
  void add(double ms);
  void clear();
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }  ///< ms; 0 when empty
  /// The q-quantile (0..1) as the sorted samples' element floor(q * (count - 1)); 0 when empty.
  double quantile(double q) const;

 private:
  static constexpr int kFine = 10000;   ///< 1 us bins over [0, 10) ms
  static constexpr int kCoarse = 9990;  ///< 1 ms bins over [10, 10000) ms
  std::array<std::uint32_t, kFine + kCoarse + 1> bins_{};
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

}  // namespace sparse_nav::core
