// Memory against observed area: a synthetic straight corridor (3 m wide, a 0.3 m deep niche
// every 2 m on both walls, so that walls have structure), laid at ANGLE degrees to the x axis,
// mapped drift-free (Mapper::processScanAt at the true poses: memory, not registration, is the
// subject) with a 181-beam, 180-degree, 20 m laser, one scan every 0.2 m.
//   Usage: tile_memory [LENGTH_M=1000] [ANGLE_DEG=45] [ROWS=10]
// Prints a Markdown table (bench/RESULTS.md): per distance, the observed-free area, the
// bounding box, the mapper's memory (tiled grids), what dense bounding-box grids would take
// (the grids' bounding-box views, cell for cell what the former GrowingGrid allocated), and the
// process's RSS. Diagonal (45 degrees), the box grows with the square of the distance, the
// observed area linearly.

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"

using sparse_nav::core::LaserScan;
using sparse_nav::core::Mapper;
using sparse_nav::core::MapperConfig;
using sparse_nav::core::Pose2;

namespace {

constexpr double kHalfWidth = 1.5;  ///< corridor half-width (m)
constexpr double kNicheDepth = 0.3, kNichePeriod = 2.0, kNicheLength = 0.6;
constexpr double kMaxRange = 20.0;

/// The wall's offset from the axis at corridor coordinate u (a niche widens it).
double wallAt(double u) {
  const double m = std::fmod(std::fmod(u, kNichePeriod) + kNichePeriod, kNichePeriod);
  return kHalfWidth + (m < kNicheLength ? kNicheDepth : 0.0);
}

/// Range along a beam from (u0, 0) at heading a (corridor frame), by marching (1 cm steps; the
/// corridor is simple and this is a benchmark's scene, not its subject).
float castBeam(double u0, double a, double length) {
  const double c = std::cos(a), s = std::sin(a);
  for (double r = 0.05; r < kMaxRange; r += 0.01) {
    const double u = u0 + c * r, v = s * r;
    if (u < 0.0 || u > length || std::abs(v) >= wallAt(u)) return static_cast<float>(r);
  }
  return static_cast<float>(kMaxRange);  // no return
}

double rssMib(bool peak) {
  if (peak) {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
  }
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * 4096.0 / (1024.0 * 1024.0);
}

/// Bytes dense grids over the grids' bounding-box views would take (as GrowingGrid did).
double denseMib(const Mapper& m) {
  const auto cells = [](const auto& g) {
    return static_cast<double>(g.width()) * static_cast<double>(g.height());
  };
  double bytes = cells(m.field().nearest()) * 4.0 + cells(m.field().scores()) +
                 cells(m.field().coarseScores()) + cells(m.freeSpace().grid());
  bytes += static_cast<double>(m.map().size()) * sizeof(sparse_nav::core::SparsePointMap2::Point);
  return bytes / (1024.0 * 1024.0);
}

double observedFreeM2(const Mapper& m) {
  const auto& g = m.freeSpace().grid();
  std::size_t n = 0;
  g.forEachTile([&](int, int, const std::uint8_t* cells) {
    n += static_cast<std::size_t>(
        std::count_if(cells, cells + g.kTileCells, [](std::uint8_t v) { return v > 0; }));
  });
  return static_cast<double>(n) * g.resolution() * g.resolution();
}

}  // namespace

int main(int argc, char** argv) {
  const double length = argc > 1 ? std::atof(argv[1]) : 1000.0;
  const double angle = (argc > 2 ? std::atof(argv[2]) : 45.0) * M_PI / 180.0;
  const int rows = argc > 3 ? std::max(1, std::atoi(argv[3])) : 10;
  if (!(length >= 10.0) || !std::isfinite(angle)) {
    std::fprintf(stderr, "usage: tile_memory [LENGTH_M>=10] [ANGLE_DEG] [ROWS]\n");
    return 2;
  }
  Mapper mapper{MapperConfig()};
  LaserScan scan;
  scan.angle_min = -M_PI / 2;
  scan.angle_increment = M_PI / 180.0;
  scan.range_min = 0.05;
  scan.range_max = kMaxRange;
  const double step = 0.2;
  const int scans = static_cast<int>(length / step);
  const int every = std::max(1, scans / rows);
  const double ca = std::cos(angle), sa = std::sin(angle);
  std::printf("Corridor %.0f m at %.0f deg, %d scans (181 beams, 20 m), drift-free\n\n", length,
              angle * 180.0 / M_PI, scans);
  std::printf(
      "| distance (m) | map points | observed free (m^2) | bounding box (m^2) | "
      "map memory (MiB) | dense grids (MiB) | RSS (MiB) | peak RSS (MiB) |\n"
      "|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int k = 0; k <= scans; ++k) {
    const double u = k * step;
    scan.stamp = k * 0.1;
    scan.ranges.clear();
    for (int b = 0; b < 181; ++b)
      scan.ranges.push_back(castBeam(u, scan.angle_min + b * scan.angle_increment, length));
    mapper.processScanAt(scan, Pose2(ca * u, sa * u, angle));
    if (k % every != 0 && k != scans) continue;
    const auto& g = mapper.freeSpace().grid();
    const double box = g.width() * g.resolution() * g.height() * g.resolution();
    std::printf("| %.0f | %zu | %.0f | %.0f | %.2f | %.1f | %.1f | %.1f |\n", u,
                mapper.map().size(), observedFreeM2(mapper), box,
                static_cast<double>(mapper.memoryBytes()) / (1024.0 * 1024.0), denseMib(mapper),
                rssMib(false), rssMib(true));
  }
  return 0;
}
