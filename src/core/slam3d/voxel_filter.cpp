#include "sparse_nav/core/slam3d/voxel_filter.hpp"

#include <cmath>
#include <cstdint>

#include <tsl/robin_set.h>

namespace sparse_nav::core {
namespace {

/// Voxel coordinates packed into one 64-bit key (21 bits per axis: +-1e6 voxels, i.e. +-10 km
/// at 1 cm; scans are range-limited long before that).
std::uint64_t packKey(const Eigen::Vector3d& p, double inv) {
  std::uint64_t key = 0;
  for (int d = 0; d < 3; ++d) {
    const auto c = static_cast<std::int64_t>(std::floor(p[d] * inv));
    key = (key << 21) | (static_cast<std::uint64_t>(c) & ((std::uint64_t{1} << 21) - 1));
  }
  return key;
}

/// std::hash<uint64_t> is the identity, and the set masks the low bits: those hold only z, so
/// every column of voxels would collide. splitmix64's finaliser spreads all 64 bits.
struct MixHash {
  std::size_t operator()(std::uint64_t x) const {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return static_cast<std::size_t>(x);
  }
};

}  // namespace

std::vector<Eigen::Vector3d> voxelSubsample(const std::vector<Eigen::Vector3d>& points,
                                            double voxel, double min_range, double max_range) {
  std::vector<Eigen::Vector3d> out;
  const double min2 = min_range * min_range, max2 = max_range * max_range;
  const bool all = !(voxel > 0.0);
  const double inv = all ? 0.0 : 1.0 / voxel;
  tsl::robin_set<std::uint64_t, MixHash> seen;
  if (!all) seen.reserve(points.size() / 4);
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    const double r2 = p.squaredNorm();
    if (r2 < min2 || r2 > max2) continue;
    if (all || seen.insert(packKey(p, inv)).second) out.push_back(p);
  }
  return out;
}

std::vector<Eigen::Vector3d> strideSubsample(const std::vector<Eigen::Vector3d>& points,
                                             std::size_t max_points) {
  if (max_points == 0 || points.size() <= max_points) return points;
  std::vector<Eigen::Vector3d> out;
  out.reserve(max_points);
  const double step = static_cast<double>(points.size()) / static_cast<double>(max_points);
  for (std::size_t i = 0; i < max_points; ++i)
    out.push_back(points[static_cast<std::size_t>(static_cast<double>(i) * step)]);
  return out;
}

}  // namespace sparse_nav::core
