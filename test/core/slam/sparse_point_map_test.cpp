#include "sparse_nav/core/slam/sparse_point_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace sparse_nav::core {
namespace {

template <int D>
using Vec = typename SparsePointMap<D>::Vector;

/// Random cloud in [-extent, extent]^D, plus points placed just either side of cell borders
/// (cell edge = eps) so that the eps_D test has to look into neighbouring cells.
template <int D>
std::vector<Vec<D>> cloud(std::uint32_t seed, int n, double extent, double eps) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::uniform_int_distribution<int> cell(-static_cast<int>(extent / eps),
                                          static_cast<int>(extent / eps));
  std::uniform_real_distribution<double> tiny(0.0, 0.1 * eps);
  std::bernoulli_distribution coin(0.5);
  std::vector<Vec<D>> pts;
  pts.reserve(n);
  for (int i = 0; i < n; ++i) {
    Vec<D> p;
    for (int d = 0; d < D; ++d) p[d] = u(rng);
    if (i % 3 == 0) {
      // Straddle a border in one or more axes: k * eps +- tiny.
      for (int d = 0; d < D; ++d)
        if (d == 0 || coin(rng)) p[d] = cell(rng) * eps + (coin(rng) ? tiny(rng) : -tiny(rng));
    }
    pts.push_back(p);
  }
  return pts;
}

/// Inserts the cloud; returns the refused points. Checks (a) and (b) of the eps_D rule by brute
/// force.
template <int D>
void checkEpsRule(std::uint32_t seed, int n, double extent, double eps) {
  typename SparsePointMap<D>::Config cfg;
  cfg.eps_d = eps;
  ASSERT_TRUE(cfg.validate().empty());
  SparsePointMap<D> map(cfg);
  const auto pts = cloud<D>(seed, n, extent, eps);
  std::vector<Vec<D>> refused;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto idx = map.insert(pts[i], pts[i], Vec<D>::Zero(), static_cast<std::uint32_t>(i));
    if (!idx) {
      refused.push_back(pts[i]);
    } else {
      EXPECT_EQ(*idx, map.size() - 1);
    }
  }
  const auto& mp = map.points();
  ASSERT_EQ(mp.size() + refused.size(), pts.size());
  // Dense enough that the rule matters.
  EXPECT_GT(refused.size(), pts.size() / 4) << "seed " << seed << " eps " << eps;
  // (a) no two map points closer than eps.
  const double e2 = eps * eps;
  for (std::size_t i = 0; i < mp.size(); ++i)
    for (std::size_t j = i + 1; j < mp.size(); ++j)
      ASSERT_GE((mp[i].position - mp[j].position).squaredNorm(), e2)
          << "map points " << i << " and " << j << " closer than eps " << eps << " (seed " << seed
          << ")";
  // (b) every refused point has a map point strictly within eps.
  for (const auto& r : refused) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : mp) best = std::min(best, (p.position - r).squaredNorm());
    ASSERT_LT(best, e2) << "refused point " << r.transpose() << " has no map point within eps";
  }
}

/// nearest() against brute force.
template <int D>
void checkNearest(std::uint32_t seed, int n, double extent, double eps) {
  typename SparsePointMap<D>::Config cfg;
  cfg.eps_d = eps;
  SparsePointMap<D> map(cfg);
  for (const auto& p : cloud<D>(seed, n, extent, eps)) map.insert(p, p, Vec<D>::Zero(), 0);
  std::mt19937 rng(seed + 1000);
  std::uniform_real_distribution<double> u(-extent - 1.0, extent + 1.0);
  const auto& mp = map.points();
  int found = 0, none = 0;
  for (const double max_d : {0.5 * eps, eps, 3.0 * eps, 0.7}) {
    for (int k = 0; k < 300; ++k) {
      Vec<D> q;
      for (int d = 0; d < D; ++d) q[d] = u(rng);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& p : mp) best = std::min(best, (p.position - q).squaredNorm());
      const auto nb = map.nearest(q, max_d);
      if (best <= max_d * max_d) {
        ASSERT_TRUE(nb.has_value()) << "q " << q.transpose() << " max_d " << max_d;
        EXPECT_DOUBLE_EQ(nb->squared_distance, best);
        EXPECT_DOUBLE_EQ((mp[nb->index].position - q).squaredNorm(), best);
        ++found;
      } else {
        EXPECT_FALSE(nb.has_value()) << "q " << q.transpose() << " max_d " << max_d;
        ++none;
      }
    }
  }
  EXPECT_GT(found, 50);
  EXPECT_GT(none, 50);
}

TEST(SparsePointMap, EpsRuleMatchesBruteForce2D) {
  for (std::uint32_t seed : {1u, 2u, 3u, 4u}) {
    checkEpsRule<2>(seed, 3000, 2.0, 0.2);
    checkEpsRule<2>(seed, 3000, 0.6, 0.05);
  }
}

TEST(SparsePointMap, EpsRuleMatchesBruteForce3D) {
  for (std::uint32_t seed : {11u, 12u, 13u}) {
    checkEpsRule<3>(seed, 3000, 0.8, 0.2);
    checkEpsRule<3>(seed, 3000, 0.2, 0.05);
  }
}

TEST(SparsePointMap, PointJustAcrossACellBorderIsRefused) {
  for (const double eps : {0.2, 0.05}) {
    SparsePointMap2::Config cfg;
    cfg.eps_d = eps;
    SparsePointMap2 map(cfg);
    const double b = 3.0 * eps;  // a cell border in x and y
    const double t = 0.01 * eps;
    ASSERT_TRUE(map.insert({b - t, 0.5 * eps}, {0, 0}, {0, 0}, 0));
    EXPECT_FALSE(map.insert({b + t, 0.5 * eps}, {0, 0}, {0, 0}, 0)) << "x border, eps " << eps;
    ASSERT_TRUE(map.insert({b - t, b - t}, {0, 0}, {0, 0}, 0));
    EXPECT_FALSE(map.insert({b + t, b + t}, {0, 0}, {0, 0}, 0)) << "corner, eps " << eps;
    EXPECT_FALSE(map.insert({b - t, b + t}, {0, 0}, {0, 0}, 0)) << "y border, eps " << eps;
    // Across zero (floor of negative coordinates).
    ASSERT_TRUE(map.insert({-t, -10 * eps}, {0, 0}, {0, 0}, 0));
    EXPECT_FALSE(map.insert({t, -10 * eps}, {0, 0}, {0, 0}, 0)) << "zero border, eps " << eps;
    // Just inside eps but two cells away in one axis is impossible; at eps - tiny in a
    // neighbour cell is refused, at eps + tiny accepted.
    ASSERT_TRUE(map.insert({20 * eps + t, 20 * eps}, {0, 0}, {0, 0}, 0));
    EXPECT_FALSE(map.insert({21 * eps, 20 * eps}, {0, 0}, {0, 0}, 0));
    EXPECT_TRUE(map.insert({21 * eps + 2 * t, 20 * eps}, {0, 0}, {0, 0}, 0));
    // Exactly eps apart (strict rule): accepted.
    ASSERT_TRUE(map.insert({-50 * eps, 0.0}, {0, 0}, {0, 0}, 0));
    EXPECT_TRUE(map.insert({-50 * eps, 0.0 + eps}, {0, 0}, {0, 0}, 0));
    EXPECT_EQ(map.size(), 7u);
  }
  SparsePointMap3::Config cfg3;
  cfg3.eps_d = 0.2;
  SparsePointMap3 map3(cfg3);
  ASSERT_TRUE(map3.insert({0.399, 0.399, 0.399}, {0, 0, 0}, {0, 0, 0}, 0));
  EXPECT_FALSE(map3.insert({0.401, 0.401, 0.401}, {0, 0, 0}, {0, 0, 0}, 0));
}

TEST(SparsePointMap, NearestMatchesBruteForce2D) {
  for (std::uint32_t seed : {21u, 22u, 23u}) {
    checkNearest<2>(seed, 2000, 2.0, 0.2);
    checkNearest<2>(seed, 2000, 0.6, 0.05);
  }
}

TEST(SparsePointMap, NearestMatchesBruteForce3D) {
  for (std::uint32_t seed : {31u, 32u}) {
    checkNearest<3>(seed, 2000, 0.8, 0.2);
    checkNearest<3>(seed, 2000, 0.3, 0.05);
  }
}

TEST(SparsePointMap, RadiusSearchMatchesBruteForce) {
  for (std::uint32_t seed : {41u, 42u, 43u}) {
    for (const double eps : {0.2, 0.05}) {
      SparsePointMap2::Config cfg;
      cfg.eps_d = eps;
      SparsePointMap2 map(cfg);
      const double extent = eps == 0.2 ? 2.0 : 0.6;
      for (const auto& p : cloud<2>(seed, 2000, extent, eps)) map.insert(p, p, {0, 0}, 0);
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> u(-extent - 1.0, extent + 1.0);
      int empty = 0, nonempty = 0;
      for (const double r : {0.01, eps, 2.5 * eps, 0.5}) {
        for (int k = 0; k < 200; ++k) {
          const Eigen::Vector2d q(u(rng), u(rng));
          std::vector<std::uint32_t> got{12345678u};  // appended to, not cleared
          map.radiusSearch(q, r, got);
          ASSERT_EQ(got.front(), 12345678u);
          got.erase(got.begin());
          std::sort(got.begin(), got.end());
          std::vector<std::uint32_t> want;
          for (std::uint32_t i = 0; i < map.size(); ++i)
            if ((map.point(i).position - q).squaredNorm() <= r * r) want.push_back(i);
          ASSERT_EQ(got, want) << "q " << q.transpose() << " r " << r;
          (want.empty() ? empty : nonempty)++;
        }
      }
      EXPECT_GT(empty, 20);
      EXPECT_GT(nonempty, 20);
    }
  }
}

TEST(SparsePointMap, NearestIfAppliesThePredicate) {
  SparsePointMap2 map;  // eps 0.2
  std::uint32_t kf = 0;
  for (const auto& p : cloud<2>(51, 2000, 2.0, 0.2)) map.insert(p, p, {0, 0}, kf++ % 5);
  std::mt19937 rng(52);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  auto keep = [&map](std::uint32_t i) { return map.point(i).keyframe % 5 == 2; };
  int found = 0, none = 0, differs = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d q(u(rng), u(rng));
    const double max_d = 0.5;
    double best = std::numeric_limits<double>::infinity();
    for (std::uint32_t i = 0; i < map.size(); ++i)
      if (keep(i)) best = std::min(best, (map.point(i).position - q).squaredNorm());
    const auto nb = map.nearestIf(q, max_d, keep);
    if (best <= max_d * max_d) {
      ASSERT_TRUE(nb.has_value());
      EXPECT_TRUE(keep(nb->index));
      EXPECT_DOUBLE_EQ(nb->squared_distance, best);
      ++found;
      const auto any = map.nearest(q, max_d);
      ASSERT_TRUE(any.has_value());
      if (any->index != nb->index) ++differs;
    } else {
      EXPECT_FALSE(nb.has_value());
      ++none;
    }
  }
  EXPECT_GT(found, 50);
  EXPECT_GT(none, 20);
  EXPECT_GT(differs, 50);  // the predicate actually changed the answer
  // A predicate that keeps nothing finds nothing.
  EXPECT_FALSE(map.nearestIf({0, 0}, 5.0, [](std::uint32_t) { return false; }).has_value());
}

TEST(SparsePointMap, KeepsKeyframeLocalAndNormal) {
  SparsePointMap2 map;
  const Eigen::Vector2d p(1.234, -5.678), local(0.25, 0.5), normal(0.6, 0.8);
  const auto i = map.insert(p, local, normal, 42);
  ASSERT_TRUE(i.has_value());
  const auto j = map.insertUnchecked({1.3, -5.7}, {9.0, -9.0}, {0, 0}, 7);  // no eps test
  EXPECT_EQ(map.size(), 2u);
  EXPECT_EQ(map.point(*i).position, p);
  EXPECT_EQ(map.point(*i).local, local);
  EXPECT_EQ(map.point(*i).normal, normal);
  EXPECT_EQ(map.point(*i).keyframe, 42u);
  EXPECT_EQ(map.point(j).keyframe, 7u);
  EXPECT_EQ(map.point(j).local, Eigen::Vector2d(9.0, -9.0));
  const auto nb = map.nearest({1.3, -5.7}, 0.01);
  ASSERT_TRUE(nb.has_value());
  EXPECT_EQ(nb->index, j);

  SparsePointMap3 map3;
  const auto k = map3.insert({1, 2, 3}, {4, 5, 6}, {0, 0, 1}, 9);
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(map3.point(*k).local, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(map3.point(*k).keyframe, 9u);

  map.clear();
  EXPECT_TRUE(map.empty());
  EXPECT_FALSE(map.nearest(p, 10.0).has_value());
  EXPECT_TRUE(map.insert(p, local, normal, 1).has_value());  // clear() forgot the cells too
}

TEST(SparsePointMap, ConfigValidation) {
  SparsePointMap2::Config c;
  EXPECT_TRUE(c.validate().empty());
  for (const double bad : {0.0, -0.1, 11.0, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    c.eps_d = bad;
    EXPECT_NE(c.validate().find("eps_d"), std::string::npos) << bad;
  }
}

}  // namespace
}  // namespace sparse_nav::core
