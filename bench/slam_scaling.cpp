// Flat-cost benchmark: per-scan time against map size while mapping a log, then a second pass
// over the same log in the map it built (mapping mode, started at the first pass's first pose),
// which must add almost no points: the sparse map grows with explored area, not with time.
//   Usage: slam_scaling LOG [DECILES=10]
// Prints Markdown tables (bench/RESULTS.md).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/log_reader.hpp"

using sparse_nav::core::Mapper;
using sparse_nav::core::MapperConfig;
using sparse_nav::core::Pose2;

namespace {

struct Pass {
  std::vector<double> ms;
  std::vector<std::size_t> points;  ///< map size after each scan
};

Pass run(const std::string& log, Mapper& mapper) {
  Pass pass;
  auto reader = sparse_nav::io::openLog(log);
  sparse_nav::io::LogRecord r;
  while (reader->next(r)) {
    const std::optional<Pose2> odom =
        r.has_odometry ? std::optional<Pose2>(r.odometry) : std::nullopt;
    const auto t0 = std::chrono::steady_clock::now();
    mapper.processScan(r.scan, odom);
    pass.ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    pass.points.push_back(mapper.map().size());
  }
  return pass;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: slam_scaling LOG [DECILES]\n");
    return 2;
  }
  const int parts = argc > 2 ? std::max(2, std::atoi(argv[2])) : 10;
  try {
    Mapper mapper{MapperConfig()};
    const Pass first = run(argv[1], mapper);
    const std::size_t n = first.ms.size();
    std::printf("Per-scan time against map size, %s (%zu scans)\n\n", argv[1], n);
    std::printf("| scans | map points at end | median ms | max ms |\n|---|---|---|---|\n");
    for (int k = 0; k < parts; ++k) {
      const std::size_t a = n * k / parts, b = n * (k + 1) / parts;
      std::vector<double> slice(first.ms.begin() + a, first.ms.begin() + b);
      std::printf("| %zu-%zu | %zu | %.3f | %.3f |\n", a, b - 1, first.points[b - 1], median(slice),
                  *std::max_element(slice.begin(), slice.end()));
    }
    const std::size_t size_after_first = mapper.map().size();
    mapper.setPose(mapper.trajectory().front());
    const Pass second = run(argv[1], mapper);
    const std::size_t size_after_second = mapper.map().size();
    std::printf(
        "\nRe-mapping the same log in its own map: %zu -> %zu points (+%.2f %%), "
        "second-pass median %.3f ms, %zu rejected in total\n",
        size_after_first, size_after_second,
        100.0 * (static_cast<double>(size_after_second) - size_after_first) / size_after_first,
        median(second.ms), mapper.counters().rejected);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slam_scaling: %s\n", e.what());
    return 2;
  }
  return 0;
}
