#pragma once
// The poster's sparse point map: registered scan points are added only where the map has no
// point closer than eps_D yet, so the map grows with explored area, not with time.
//
// Storage is a hash grid keyed by integer cell coordinates (cell edge = eps_D), so the eps_D
// test, nearest-neighbour and radius queries touch a fixed number of cells whatever the map
// size. D is the dimension: 2 for the laser mapper, 3 for the 3D mapper (surface_map3.hpp);
// nothing here is 2D-specific.
//
// A cell's points are a list threaded through the points (next_, 4 bytes a point), in insertion
// order; the hash grid holds each cell's first and last point (16 bytes). A vector per cell
// cost ~140 bytes a point (a 32-byte entry, half-empty buckets, a heap block per cell; the
// campus log's 75 k points: 10.5 MB); the list visits the same points in the same order
// (insertion order, kept through removeSwap), so every query answers the same, ties included.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <tsl/robin_map.h>

namespace sparse_nav::core {

template <int D>
class SparsePointMap {
 public:
  using Vector = Eigen::Matrix<double, D, 1>;
  using CellKey = Eigen::Matrix<std::int32_t, D, 1>;

  struct Config {
    /// Minimum distance between two map points (m). The poster uses 0.2 m.
    double eps_d = 0.2;
    /// Returns an empty string when valid, else a message naming the bad field.
    std::string validate() const {
      if (!(eps_d > 0.0) || !std::isfinite(eps_d) || eps_d > 10.0)
        return "eps_d must be in (0, 10] m, got " + std::to_string(eps_d);
      return {};
    }
  };

  struct Point {
    Vector position;  ///< map frame
    Vector local;     ///< in the frame of the keyframe it came from
    Vector normal;    ///< unit surface normal in the map frame, zero when unknown
    std::uint32_t keyframe = 0;
  };

  struct Neighbor {
    std::uint32_t index = 0;
    double squared_distance = std::numeric_limits<double>::infinity();
  };

  explicit SparsePointMap(const Config& config = Config()) : config_(config) {
    inv_cell_ = 1.0 / config_.eps_d;
  }

  const Config& config() const { return config_; }
  std::size_t size() const { return points_.size(); }
  bool empty() const { return points_.empty(); }
  const std::vector<Point>& points() const { return points_; }
  const Point& point(std::uint32_t i) const { return points_[i]; }

  /// The eps_D rule: true when some map point lies closer than eps_D to p (strictly).
  bool hasPointWithin(const Vector& p, double radius) const {
    const double r2 = radius * radius;
    bool found = false;
    forEachInCells(p, radius, [&](std::uint32_t i) {
      if ((points_[i].position - p).squaredNorm() < r2) found = true;
      return !found;
    });
    return found;
  }

  /// Adds p if no map point is closer than eps_D. Returns the new index or nullopt.
  std::optional<std::uint32_t> insert(const Vector& p, const Vector& local, const Vector& normal,
                                      std::uint32_t keyframe) {
    if (!p.allFinite() || hasPointWithin(p, config_.eps_d)) return std::nullopt;
    return insertUnchecked(p, local, normal, keyframe);
  }

  /// Adds p without the eps_D test (used when loading a saved map).
  std::uint32_t insertUnchecked(const Vector& p, const Vector& local, const Vector& normal,
                                std::uint32_t keyframe) {
    const auto index = static_cast<std::uint32_t>(points_.size());
    points_.push_back(Point{p, local, normal, keyframe});
    next_.push_back(kEnd);
    const auto [cell, added] = cells_.try_emplace(key(p), CellList{index, index});
    if (!added) {
      next_[cell->second.last] = index;
      cell.value().last = index;
    }
    return index;
  }

  /// Nearest map point within max_distance of q, if any.
  std::optional<Neighbor> nearest(const Vector& q, double max_distance) const {
    Neighbor best;
    best.squared_distance = max_distance * max_distance;
    bool found = false;
    forEachInCells(q, max_distance, [&](std::uint32_t i) {
      const double d2 = (points_[i].position - q).squaredNorm();
      if (d2 <= best.squared_distance) {
        best = Neighbor{i, d2};
        found = true;
      }
      return true;
    });
    if (!found) return std::nullopt;
    return best;
  }

  /// Nearest map point within max_distance of q among those for which keep(index) is true.
  template <typename Predicate>
  std::optional<Neighbor> nearestIf(const Vector& q, double max_distance, Predicate&& keep) const {
    Neighbor best;
    best.squared_distance = max_distance * max_distance;
    bool found = false;
    forEachInCells(q, max_distance, [&](std::uint32_t i) {
      const double d2 = (points_[i].position - q).squaredNorm();
      if (d2 <= best.squared_distance && keep(i)) {
        best = Neighbor{i, d2};
        found = true;
      }
      return true;
    });
    if (!found) return std::nullopt;
    return best;
  }

  /// Indices of all map points within radius of q (unordered), appended to out.
  void radiusSearch(const Vector& q, double radius, std::vector<std::uint32_t>& out) const {
    const double r2 = radius * radius;
    forEachInCells(q, radius, [&](std::uint32_t i) {
      if ((points_[i].position - q).squaredNorm() <= r2) out.push_back(i);
      return true;
    });
  }

  /// Removes point i; the last point takes its index (so indices stay dense). Returns the old
  /// index of the point that moved into i, nullopt when i was the last.
  std::optional<std::uint32_t> removeSwap(std::uint32_t i) {
    const auto last = static_cast<std::uint32_t>(points_.size() - 1);
    const auto cell = cells_.find(key(points_[i].position));
    CellList& in_cell = cell.value();
    const std::uint32_t before_i = predecessor(in_cell, i);
    (before_i == kEnd ? in_cell.first : next_[before_i]) = next_[i];
    if (in_cell.last == i) in_cell.last = before_i;
    if (in_cell.first == kEnd) cells_.erase(cell);
    std::optional<std::uint32_t> moved;
    if (i != last) {
      // `last` becomes i where it stands in its cell's list (the order stays).
      CellList& of_last = cells_.find(key(points_[last].position)).value();
      const std::uint32_t before_last = predecessor(of_last, last);
      (before_last == kEnd ? of_last.first : next_[before_last]) = i;
      next_[i] = next_[last];
      if (of_last.last == last) of_last.last = i;
      points_[i] = points_[last];
      moved = last;
    }
    points_.pop_back();
    next_.pop_back();
    return moved;
  }

  void clear() {
    points_.clear();
    next_.clear();
    cells_.clear();
  }

  /// The hash grid's buckets (their entries; tsl's few bytes of bookkeeping a bucket not
  /// counted) and the cell lists' links; the points' own memory is size() * sizeof(Point).
  std::size_t indexMemoryBytes() const {
    return next_.capacity() * sizeof(std::uint32_t) +
           cells_.bucket_count() * sizeof(typename Cells::value_type);
  }

 private:
  struct KeyHash {
    std::size_t operator()(const CellKey& k) const {
      // Large primes as in Teschner et al., "Optimized Spatial Hashing for Collision Detection".
      static constexpr std::uint64_t kPrimes[3] = {73856093u, 19349669u, 83492791u};
      std::uint64_t h = 0;
      for (int d = 0; d < D; ++d) h ^= static_cast<std::uint64_t>(k[d]) * kPrimes[d % 3];
      return static_cast<std::size_t>(h);
    }
  };

  static constexpr std::uint32_t kEnd = std::numeric_limits<std::uint32_t>::max();
  /// A cell's points: first and last of the list threaded through next_ (kEnd: none).
  struct CellList {
    std::uint32_t first = kEnd;
    std::uint32_t last = kEnd;
  };
  using Cells = tsl::robin_map<CellKey, CellList, KeyHash>;

  /// The point before i in its cell's list (kEnd when i is the first); i is in the list.
  std::uint32_t predecessor(const CellList& cell, std::uint32_t i) const {
    std::uint32_t before = kEnd;
    for (std::uint32_t j = cell.first; j != i; j = next_[j]) before = j;
    return before;
  }

  CellKey key(const Vector& p) const {
    CellKey k;
    for (int d = 0; d < D; ++d) k[d] = static_cast<std::int32_t>(std::floor(p[d] * inv_cell_));
    return k;
  }

  /// Calls f(index) for every point in the cells overlapping the cube of half-edge `radius`
  /// around q; stops early when f returns false.
  template <typename F>
  void forEachInCells(const Vector& q, double radius, F&& f) const {
    // Non-finite or absurdly far queries have no neighbours (and must not overflow the keys).
    constexpr double kLimit = 1e9;
    if (!q.allFinite() || !(radius >= 0.0) || radius > kLimit) return;
    for (int d = 0; d < D; ++d)
      if (std::abs(q[d]) * inv_cell_ > kLimit || radius * inv_cell_ > kLimit) return;
    CellKey lo, hi;
    for (int d = 0; d < D; ++d) {
      lo[d] = static_cast<std::int32_t>(std::floor((q[d] - radius) * inv_cell_));
      hi[d] = static_cast<std::int32_t>(std::floor((q[d] + radius) * inv_cell_));
    }
    CellKey k = lo;
    while (true) {
      const auto it = cells_.find(k);
      if (it != cells_.end()) {
        for (std::uint32_t i = it->second.first; i != kEnd; i = next_[i])
          if (!f(i)) return;
      }
      int d = 0;
      for (; d < D; ++d) {
        if (++k[d] <= hi[d]) break;
        k[d] = lo[d];
      }
      if (d == D) return;
    }
  }

  Config config_;
  double inv_cell_;
  std::vector<Point> points_;
  std::vector<std::uint32_t> next_;  ///< the next point in the same cell, kEnd after the last
  Cells cells_;
};

using SparsePointMap2 = SparsePointMap<2>;
using SparsePointMap3 = SparsePointMap<3>;

}  // namespace sparse_nav::core
