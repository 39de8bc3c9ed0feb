#include "sparse_nav/core/slam/nearest_point_field.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sparse_nav::core {
namespace {

struct Filled {
  NearestPointField field;
  std::vector<Eigen::Vector2d> points;
};

Filled fill(std::uint32_t seed, int n, double extent, const NearestPointField::Config& cfg = {}) {
  Filled f{NearestPointField(cfg), {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  for (int i = 0; i < n; ++i) {
    f.points.emplace_back(u(rng), u(rng));
    f.field.addPoint(f.points.back(), i, [&f](std::int32_t j) { return f.points[j]; });
  }
  return f;
}

double bruteNearest(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) best = std::min(best, (p - q).norm());
  return best;
}

Eigen::Vector2d cellCenter(const TiledGrid<std::uint8_t>& g, int lx, int ly) {
  return {(g.minX() + lx + 0.5) * g.resolution(), (g.minY() + ly + 0.5) * g.resolution()};
}

TEST(NearestPointField, NearestIndexWithinOneCellDiagonalOfBruteForce) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    // Sparse points (so that many queries are far from every point) in a 6 m square.
    const Filled f = fill(seed, 60, 3.0);
    const auto& cfg = f.field.config();
    const double diag = std::sqrt(2.0) * cfg.resolution;
    std::mt19937 rng(seed + 100);
    std::uniform_real_distribution<double> u(-4.5, 4.5);
    int near = 0, far = 0;
    for (int k = 0; k < 4000; ++k) {
      const Eigen::Vector2d q(u(rng), u(rng));
      const double d = bruteNearest(f.points, q);
      const std::int32_t i = f.field.nearestIndex(q);
      if (d < cfg.radius - 0.5 * diag) {
        // The cell centre is within the radius of the true nearest point: the cell is set.
        ASSERT_GE(i, 0) << "q " << q.transpose() << " d " << d;
        ASSERT_LT(i, static_cast<std::int32_t>(f.points.size()));
        EXPECT_LE((f.points[i] - q).norm(), d + diag + 1e-12) << "q " << q.transpose();
        ++near;
      } else if (d > cfg.radius + 0.5 * diag) {
        EXPECT_EQ(i, -1) << "q " << q.transpose() << " is " << d << " m from every point";
        ++far;
      }
    }
    EXPECT_GT(near, 500);
    EXPECT_GT(far, 500);
  }
}

TEST(NearestPointField, CellNearestIsExactForTheCellCentre) {
  const Filled f = fill(7, 300, 2.0);
  const auto& g = f.field.nearest();
  int checked = 0;
  for (int ly = 0; ly < g.height(); ly += 3) {
    for (int lx = 0; lx < g.width(); lx += 3) {
      const std::int32_t i = g.at(lx, ly);
      if (i < 0) continue;
      const Eigen::Vector2d c((g.minX() + lx + 0.5) * g.resolution(),
                              (g.minY() + ly + 0.5) * g.resolution());
      EXPECT_NEAR((f.points[i] - c).norm(), bruteNearest(f.points, c), 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

// A point with a normal scores as a piece of wall: full score along the wall within
// segment_half_length, falling off across it; the nearest-point lookup is unchanged.
TEST(NearestPointField, PointWithNormalScoresAsAWallSegment) {
  NearestPointFieldConfig config;
  config.segment_half_length = 0.1;
  NearestPointField field(config);
  NearestPointField plain(config);
  const Eigen::Vector2d p(1.025, 2.025), n(0.0, 1.0);  // a wall along x, facing +y
  field.addPoint(
      p, 0, [&p](std::int32_t) { return p; }, n);
  plain.addPoint(p, 0, [&p](std::int32_t) { return p; });
  const double inv = 1.0 / config.resolution;
  const auto score = [inv](const NearestPointField& f, double x, double y) {
    return f.scores().atGlobal(TiledGrid<std::uint8_t>::globalCell(x, inv),
                               TiledGrid<std::uint8_t>::globalCell(y, inv));
  };
  // 0.1 m along the wall: as good as the point itself with a normal, lower without.
  EXPECT_EQ(score(field, p.x() + 0.1, p.y()), score(field, p.x(), p.y()));
  EXPECT_LT(score(plain, p.x() + 0.1, p.y()), score(plain, p.x(), p.y()));
  // 0.1 m across the wall: the same fall-off as a plain point.
  EXPECT_EQ(score(field, p.x(), p.y() + 0.1), score(plain, p.x(), p.y() + 0.1));
  // Beyond the segment's end the score falls again.
  EXPECT_LT(score(field, p.x() + 0.3, p.y()), score(field, p.x() + 0.1, p.y()));
  // The nearest-point lookup does not depend on the normal.
  EXPECT_EQ(field.nearestIndex({p.x() + 0.3, p.y()}), plain.nearestIndex({p.x() + 0.3, p.y()}));
  // Invalid half lengths are refused.
  config.segment_half_length = -0.1;
  EXPECT_NE(config.validate(), "");
}

TEST(NearestPointField, ScoresDecreaseWithDistance) {
  // One point: the score of a cell is a non-increasing function of its centre's distance.
  NearestPointField field;
  const Eigen::Vector2d p(0.37, -1.12);
  field.addPoint(p, 0, [&p](std::int32_t) { return p; });
  const auto& s = field.scores();
  std::vector<std::pair<double, int>> by_distance;
  for (int ly = 0; ly < s.height(); ++ly)
    for (int lx = 0; lx < s.width(); ++lx)
      by_distance.emplace_back((cellCenter(s, lx, ly) - p).norm(), s.at(lx, ly));
  std::sort(by_distance.begin(), by_distance.end());
  ASSERT_GT(by_distance.size(), 100u);
  for (std::size_t k = 1; k < by_distance.size(); ++k)
    ASSERT_LE(by_distance[k].second, by_distance[k - 1].second)
        << "score rises from " << by_distance[k - 1].second << " at " << by_distance[k - 1].first
        << " m to " << by_distance[k].second << " at " << by_distance[k].first << " m";
  // The point's own cell scores high, cells beyond the radius zero, and it really decreases.
  const double half_diag = std::sqrt(0.5) * field.config().resolution;
  EXPECT_GE(by_distance.front().second,
            std::floor(255.0 * std::exp(-half_diag * half_diag /
                                        (2.0 * std::pow(field.config().score_sigma, 2)))));
  EXPECT_GT(by_distance.front().second, 200);
  for (const auto& [d, score] : by_distance) {
    if (d > field.config().radius) {
      EXPECT_EQ(score, 0) << d;
    }
  }
  EXPECT_GT(by_distance.front().second,
            s.atGlobal(TiledGrid<std::uint8_t>::globalCell(p.x() + 0.2, 1.0 / s.resolution()),
                       TiledGrid<std::uint8_t>::globalCell(p.y(), 1.0 / s.resolution())));

  // Many points: the score follows the distance to the nearest point (ties aside).
  const Filled f = fill(8, 200, 2.0);
  const auto& sm = f.field.scores();
  const auto& nm = f.field.nearest();
  ASSERT_EQ(sm.width(), nm.width());
  ASSERT_EQ(sm.height(), nm.height());
  ASSERT_EQ(sm.minX(), nm.minX());
  ASSERT_EQ(sm.minY(), nm.minY());
  by_distance.clear();
  for (int ly = 0; ly < sm.height(); ly += 2)
    for (int lx = 0; lx < sm.width(); lx += 2)
      by_distance.emplace_back(bruteNearest(f.points, cellCenter(sm, lx, ly)), sm.at(lx, ly));
  std::sort(by_distance.begin(), by_distance.end());
  for (std::size_t k = 1; k < by_distance.size(); ++k)
    ASSERT_LE(by_distance[k].second, by_distance[k - 1].second) << by_distance[k].first;
}

TEST(NearestPointField, CoarseScoreBoundsEveryFineScoreItCovers) {
  for (std::uint32_t seed : {11u, 12u}) {
    const Filled f = fill(seed, 150, 2.5);
    const auto& fine = f.field.scores();
    const auto& coarse = f.field.coarseScores();
    ASSERT_DOUBLE_EQ(coarse.resolution(), NearestPointField::kCoarseFactor * fine.resolution());
    const int k = NearestPointField::kCoarseFactor;
    int nonzero = 0, tight = 0;
    for (int ly = 0; ly < fine.height(); ++ly) {
      for (int lx = 0; lx < fine.width(); ++lx) {
        const int v = fine.at(lx, ly);
        if (v == 0) continue;
        ++nonzero;
        const int gx = fine.minX() + lx, gy = fine.minY() + ly;
        const int cx = gx >= 0 ? gx / k : -((-gx + k - 1) / k);
        const int cy = gy >= 0 ? gy / k : -((-gy + k - 1) / k);
        const int c = coarse.atGlobal(cx, cy);
        ASSERT_GE(c, v) << "fine cell " << gx << "," << gy << " coarse " << cx << "," << cy;
        if (c == v) ++tight;
        // Also the coarse cell found from the world coordinate of the fine centre.
        const Eigen::Vector2d w = cellCenter(fine, lx, ly);
        ASSERT_GE(coarse.atGlobal(coarse.cellX(w.x()) + coarse.minX(),
                                  coarse.cellY(w.y()) + coarse.minY()),
                  v);
      }
    }
    EXPECT_GT(nonzero, 1000);
    EXPECT_GT(tight, nonzero / 8);  // the coarse value is the max, not just any upper bound
  }
}

TEST(NearestPointField, ClearEmptiesAndValidate) {
  Filled f = fill(21, 20, 1.0);
  EXPECT_GE(f.field.nearestIndex(f.points[3]), 0);
  f.field.clear();
  EXPECT_TRUE(f.field.scores().empty());
  EXPECT_EQ(f.field.nearestIndex(f.points[3]), -1);

  NearestPointField::Config c;
  EXPECT_TRUE(c.validate().empty());
  c.resolution = 0.0;
  EXPECT_FALSE(c.validate().empty());
  c = {};
  c.radius = 0.5 * c.resolution;
  EXPECT_FALSE(c.validate().empty());
  c = {};
  c.score_sigma = 2.0 * c.radius;
  EXPECT_FALSE(c.validate().empty());
  c = {};
  c.score_sigma = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(c.validate().empty());
}

TEST(NearestPointField, WithoutScoresTheLookupIsTheSameAndScoresStayEmpty) {
  NearestPointField::Config lean;
  lean.with_scores = false;
  const Filled a = fill(11, 300, 4.0);
  const Filled b = fill(11, 300, 4.0, lean);
  EXPECT_TRUE(b.field.scores().empty());
  EXPECT_FALSE(a.field.scores().empty());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.5, 4.5);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d q(u(rng), u(rng));
    EXPECT_EQ(a.field.nearestIndex(q), b.field.nearestIndex(q));
  }
}

}  // namespace
}  // namespace sparse_nav::core
