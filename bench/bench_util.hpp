#pragma once
// Shared by the dataset benchmarks under bench/: wall-clock milliseconds, quantiles, and the
// "--name value" argument loop.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace sparse_nav::bench {

using Clock = std::chrono::steady_clock;
inline double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The q-quantile (0..1) of v, linearly interpolated between order statistics; NaN when empty.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

/// Calls option(name, value) for each "--name value" pair of argv; exits with status 2 and a
/// message naming `program` when a value is missing or option returns false (unknown name).
inline void forEachOption(
    int argc, char** argv, const char* program,
    const std::function<bool(const std::string&, const std::string&)>& option) {
  for (int i = 1; i < argc; ++i) {
    const std::string name = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: %s needs a value\n", program, name.c_str());
      std::exit(2);
    }
    const std::string value = argv[++i];
    if (!option(name, value)) {
      std::fprintf(stderr, "%s: unknown argument '%s'\n", program, name.c_str());
      std::exit(2);
    }
  }
}

}  // namespace sparse_nav::bench
