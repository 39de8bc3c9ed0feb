// SparsePointMap's cell lists (threaded through the points) against the former storage, a vector
// of indices per cell: the same points visited in the same order by every query, through
// inserts, unchecked inserts (many points in one cell) and removeSwap, so that the mapper's
// answers (nearest's ties included) cannot change with the storage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {
namespace {

/// The former storage: a vector of indices per cell, in insertion order; removal erases (the
/// order stays), the moved last point is renamed where it stands.
class VectorCells {
 public:
  explicit VectorCells(double eps) : inv_cell_(1.0 / eps) {}
  void insert(const Eigen::Vector2d& p) {
    cells_[key(p)].push_back(static_cast<std::uint32_t>(points_.size()));
    points_.push_back(p);
  }
  void removeSwap(std::uint32_t i) {
    const auto last = static_cast<std::uint32_t>(points_.size() - 1);
    auto cell = cells_.find(key(points_[i]));
    cell->second.erase(std::find(cell->second.begin(), cell->second.end(), i));
    if (cell->second.empty()) cells_.erase(cell);
    if (i != last) {
      auto& of_last = cells_.find(key(points_[last]))->second;
      std::replace(of_last.begin(), of_last.end(), last, i);
      points_[i] = points_[last];
    }
    points_.pop_back();
  }
  /// Every index within radius of q, cells in SparsePointMap's order (x fastest, then y).
  std::vector<std::uint32_t> radiusSearch(const Eigen::Vector2d& q, double radius) const {
    std::vector<std::uint32_t> out;
    const auto lo = key(q - Eigen::Vector2d::Constant(radius));
    const auto hi = key(q + Eigen::Vector2d::Constant(radius));
    for (int y = lo.second; y <= hi.second; ++y)
      for (int x = lo.first; x <= hi.first; ++x) {
        const auto it = cells_.find({x, y});
        if (it == cells_.end()) continue;
        for (const std::uint32_t i : it->second)
          if ((points_[i] - q).squaredNorm() <= radius * radius) out.push_back(i);
      }
    return out;
  }
  std::size_t size() const { return points_.size(); }

 private:
  std::pair<int, int> key(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor(p.x() * inv_cell_)),
            static_cast<int>(std::floor(p.y() * inv_cell_))};
  }
  double inv_cell_;
  std::vector<Eigen::Vector2d> points_;
  std::map<std::pair<int, int>, std::vector<std::uint32_t>> cells_;
};

TEST(SparsePointMapCells, QueriesVisitThePointsInTheFormerOrder) {
  const double eps = 0.2;
  SparsePointMap2::Config cfg;
  cfg.eps_d = eps;
  SparsePointMap2 map(cfg);
  VectorCells former(eps);
  std::mt19937 rng(7);
  // A lattice of quarter cells: many points per cell (unchecked inserts) and exact ties.
  std::uniform_int_distribution<int> lattice(-16, 16);
  std::uniform_real_distribution<double> u(-4.2, 4.2);
  std::uniform_int_distribution<int> action(0, 9);
  auto lattice_point = [&] { return Eigen::Vector2d(0.05 * lattice(rng), 0.05 * lattice(rng)); };
  int removed = 0, moved = 0, long_cells = 0, ties = 0, refused = 0;
  for (int step = 0; step < 20000; ++step) {
    const int a = action(rng);
    if (a < 4) {
      const Eigen::Vector2d p = lattice_point();
      map.insertUnchecked(p, p, Eigen::Vector2d::Zero(), 0);
      former.insert(p);
    } else if (a < 6) {
      const Eigen::Vector2d p(u(rng), u(rng));
      if (map.insert(p, p, Eigen::Vector2d::Zero(), 0))
        former.insert(p);
      else
        ++refused;
    } else if (a < 8 && map.size() > 0) {
      const auto i = static_cast<std::uint32_t>(
          std::uniform_int_distribution<std::size_t>(0, map.size() - 1)(rng));
      const auto from = map.removeSwap(i);
      former.removeSwap(i);
      ++removed;
      if (from) {
        ++moved;
        EXPECT_EQ(*from, map.size());
      }
    } else {
      const Eigen::Vector2d q = a == 8 ? lattice_point() : Eigen::Vector2d(u(rng), u(rng));
      const double r = std::uniform_real_distribution<double>(0.0, 0.6)(rng);
      std::vector<std::uint32_t> got;
      map.radiusSearch(q, r, got);
      ASSERT_EQ(got, former.radiusSearch(q, r)) << "step " << step;
      // nearest keeps the last of equal distances in visiting order: the former's answer.
      const auto nb = map.nearest(q, r);
      const std::vector<std::uint32_t> near = former.radiusSearch(q, r);
      ASSERT_EQ(nb.has_value(), !near.empty());
      if (nb) {
        double best = std::numeric_limits<double>::infinity();
        for (const std::uint32_t i : near)
          best = std::min(best, (map.point(i).position - q).squaredNorm());
        std::uint32_t want = 0;
        int equal = 0;
        for (const std::uint32_t i : near)
          if ((map.point(i).position - q).squaredNorm() == best) {
            want = i;
            ++equal;
          }
        EXPECT_EQ(nb->index, want);
        if (equal > 1) ++ties;
      }
      EXPECT_EQ(map.hasPointWithin(q, r), std::any_of(near.begin(), near.end(), [&](auto i) {
                  return (map.point(i).position - q).squaredNorm() < r * r;
                }));
      if (near.size() >= 8) ++long_cells;
    }
    ASSERT_EQ(map.size(), former.size());
  }
  EXPECT_GT(removed, 2000);
  EXPECT_GT(moved, 1500);
  EXPECT_GT(ties, 100);        // equal distances happened: the order was tested
  EXPECT_GT(long_cells, 100);  // cells of many points
  EXPECT_GT(refused, 100);
  // Removing everything leaves an empty map that takes points again.
  while (map.size() > 0) map.removeSwap(0);
  EXPECT_FALSE(map.nearest({0, 0}, 10.0).has_value());
  EXPECT_TRUE(map.insert({0.01, 0.01}, {0, 0}, {0, 0}, 0).has_value());
}

TEST(SparsePointMapCells, TheIndexTakesFewBytesAPoint) {
  // Points eps_D apart along walls, as a scan map has them: about one point a cell.
  SparsePointMap2 map;  // eps 0.2
  for (int wall = 0; wall < 50; ++wall)
    for (int k = 0; k < 1000; ++k)
      map.insert({0.201 * k, 3.0 * wall + 0.01 * k}, {0, 0}, {0, 0}, 0);
  ASSERT_GT(map.size(), 40000u);
  const double per_point =
      static_cast<double>(map.indexMemoryBytes()) / static_cast<double>(map.size());
  EXPECT_LT(per_point, 70.0);        // was ~140 (a vector per cell)
  EXPECT_GE(per_point, 4.0 + 16.0);  // at least a link and a cell entry
}

}  // namespace
}  // namespace sparse_nav::core
