#include "sparse_nav/core/common/scan_points.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;

LaserScan makeScan(const std::vector<float>& ranges, double angle_min, double inc) {
  LaserScan s;
  s.angle_min = angle_min;
  s.angle_increment = inc;
  s.range_min = 0.1;
  s.range_max = 10.0;
  s.ranges = ranges;
  return s;
}

TEST(ScanPoints, InvalidReadingsAreDroppedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  // config: min_range 0.05, max_range 40; scan: range_min 0.1, range_max 10.
  const std::vector<float> ranges = {
      1.0f,   // valid
      nan,    // nan_or_inf
      inf,    // nan_or_inf (no return: free-space end)
      -inf,   // nan_or_inf
      -1.0f,  // below_min (negative)
      0.0f,   // below_min
      0.03f,  // below config min_range
      0.08f,  // above config min_range, below the scan's range_min
      0.1f,   // exactly range_min: valid
      10.0f,  // == range_max: max_range (no return)
      12.0f,  // > range_max: max_range
      9.99f,  // valid
      2.5f,   // valid
  };
  const LaserScan scan = makeScan(ranges, -0.6, 0.1);
  ScanPointsConfig cfg;
  ASSERT_TRUE(cfg.validate().empty());
  const ScanPoints sp = scanToPoints(scan, cfg);
  EXPECT_EQ(sp.stats.valid, 4u);
  EXPECT_EQ(sp.stats.nan_or_inf, 3u);
  EXPECT_EQ(sp.stats.below_min, 4u);
  EXPECT_EQ(sp.stats.max_range, 2u);
  EXPECT_EQ(sp.stats.valid + sp.stats.nan_or_inf + sp.stats.below_min + sp.stats.max_range,
            ranges.size());
  ASSERT_EQ(sp.points.size(), 4u);
  // Valid points in beam order, at the right angle and range.
  const int valid_beams[] = {0, 8, 11, 12};
  for (int k = 0; k < 4; ++k) {
    const int i = valid_beams[k];
    const double a = -0.6 + 0.1 * i;
    const double r = ranges[i];
    EXPECT_NEAR(sp.points[k].x(), r * std::cos(a), 1e-6) << i;
    EXPECT_NEAR(sp.points[k].y(), r * std::sin(a), 1e-6) << i;
  }
  // No-return beams (+inf, >= range_max) give free-space ends only, never points; NaN and
  // -inf give nothing.
  ASSERT_EQ(sp.no_return_ends.size(), 3u);
  // The >= range_max beams end at the scan's range_max (10 m), in their beam direction.
  for (int k = 1; k <= 2; ++k) {
    const double a = -0.6 + 0.1 * (8 + k);
    EXPECT_NEAR(sp.no_return_ends[k].x(), 10.0 * std::cos(a), 1e-6);
    EXPECT_NEAR(sp.no_return_ends[k].y(), 10.0 * std::sin(a), 1e-6);
  }
  for (const Vec& e : sp.no_return_ends)
    for (const Vec& p : sp.points) EXPECT_GT((e - p).norm(), 1e-6);

  // A scan's range_max beyond the config's max_range: readings in between are max_range too.
  LaserScan far = makeScan({5.0f, 35.0f, 45.0f, 50.0f}, 0.0, 0.1);
  far.range_max = 50.0;
  const ScanPoints fp = scanToPoints(far, cfg);
  EXPECT_EQ(fp.stats.valid, 2u);
  EXPECT_EQ(fp.stats.max_range, 2u);
  EXPECT_EQ(fp.points.size(), 2u);

  // The counters add up.
  ScanFilterStats total;
  total.add(sp.stats);
  total.add(fp.stats);
  EXPECT_EQ(total.valid, 6u);
  EXPECT_EQ(total.max_range, 4u);
  EXPECT_EQ(total.nan_or_inf, 3u);
  EXPECT_EQ(total.below_min, 4u);
}

TEST(ScanPoints, LaserMountingIsApplied) {
  LaserScan scan = makeScan({2.0f, 1.0f, 3.0f}, 0.0, M_PI / 2);
  scan.laser_in_base = Pose2(0.3, -0.1, M_PI / 2);
  const ScanPoints sp = scanToPoints(scan, ScanPointsConfig());
  EXPECT_NEAR(sp.sensor_origin.x(), 0.3, 1e-12);
  EXPECT_NEAR(sp.sensor_origin.y(), -0.1, 1e-12);
  ASSERT_EQ(sp.points.size(), 3u);
  // Beam 0 (laser +x) is base +y; beam 1 (laser +y) is base -x; beam 2 (laser -x) is base -y.
  EXPECT_NEAR(sp.points[0].x(), 0.3, 1e-6);
  EXPECT_NEAR(sp.points[0].y(), 1.9, 1e-6);
  EXPECT_NEAR(sp.points[1].x(), -0.7, 1e-6);
  EXPECT_NEAR(sp.points[1].y(), -0.1, 1e-6);
  EXPECT_NEAR(sp.points[2].x(), 0.3, 1e-6);
  EXPECT_NEAR(sp.points[2].y(), -3.1, 1e-6);

  // No-return ends are mounted too.
  LaserScan nr = makeScan({10.0f}, 0.0, 0.1);
  nr.laser_in_base = Pose2(0.3, -0.1, M_PI / 2);
  const ScanPoints np = scanToPoints(nr, ScanPointsConfig());
  ASSERT_EQ(np.no_return_ends.size(), 1u);
  EXPECT_NEAR(np.no_return_ends[0].x(), 0.3, 1e-6);
  EXPECT_GT(np.no_return_ends[0].y(), 0.0);
}

TEST(ScanPoints, NormalsOfAStraightWallArePerpendicularAndFaceTheSensor) {
  // A wall at distance 2 m in front of a laser mounted at (0.2, 0.1) with yaw 0.4: in the laser
  // frame the wall is x = 2.
  LaserScan scan;
  scan.angle_min = -1.0;
  scan.angle_increment = M_PI / 180.0;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  for (int i = 0; i < 115; ++i) {
    const double a = scan.angle_min + i * scan.angle_increment;
    scan.ranges.push_back(static_cast<float>(2.0 / std::cos(a)));
  }
  scan.laser_in_base = Pose2(0.2, 0.1, 0.4);
  const ScanPoints sp = scanToPoints(scan, ScanPointsConfig());
  ASSERT_EQ(sp.points.size(), 115u);
  std::vector<Vec> normals;
  estimateScanNormals(sp.points, sp.sensor_origin, 0.3, 6, normals);
  ASSERT_EQ(normals.size(), sp.points.size());
  const Vec wall_dir = Pose2(0, 0, 0.4).rotation() * Vec(0.0, 1.0);  // along the wall, base
  for (std::size_t i = 0; i < normals.size(); ++i) {
    ASSERT_NEAR(normals[i].norm(), 1.0, 1e-9) << i;
    EXPECT_NEAR(normals[i].dot(wall_dir), 0.0, 1e-4) << i;
    EXPECT_GT(normals[i].dot(sp.sensor_origin - sp.points[i]), 0.0) << i;
  }

  // Isolated points (fewer than 3 neighbours within the radius) and a point cloud that is not
  // line-like get a zero normal.
  // (2 m apart: farther than the widened neighbourhood of 4 x radius.)
  std::vector<Vec> sparse = {{0, 0}, {2, 0}, {4, 0}, {6, 0}};
  estimateScanNormals(sparse, Vec(0, -1), 0.3, 6, normals);
  for (const Vec& n : normals) EXPECT_EQ(n, Vec::Zero());
  std::vector<Vec> blob;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int i = 0; i < 20; ++i) blob.emplace_back(1.0 + u(rng), u(rng));
  estimateScanNormals(blob, Vec(0, 0), 0.3, 6, normals);
  int zero = 0;
  for (const Vec& n : normals) zero += n == Vec::Zero();
  EXPECT_GT(zero, 15);
}

TEST(ScanPoints, VoxelSubsampleKeepsOnePerCell) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Vec> pts;
  for (int i = 0; i < 5000; ++i) pts.emplace_back(u(rng), u(rng));
  pts.emplace_back(-1e-9, 1e-9);  // either side of zero: different cells
  pts.emplace_back(1e-9, -1e-9);
  for (const double cell : {0.08, 0.2, 0.5}) {
    const std::vector<int> kept = voxelSubsample(pts, cell);
    auto key = [cell](const Vec& p) {
      return std::pair<long, long>(static_cast<long>(std::floor(p.x() / cell)),
                                   static_cast<long>(std::floor(p.y() / cell)));
    };
    std::set<std::pair<long, long>> kept_cells, all_cells;
    for (const Vec& p : pts) all_cells.insert(key(p));
    for (std::size_t k = 0; k < kept.size(); ++k) {
      ASSERT_GE(kept[k], 0);
      ASSERT_LT(kept[k], static_cast<int>(pts.size()));
      if (k > 0) {
        EXPECT_LT(kept[k - 1], kept[k]) << "order is kept";
      }
      EXPECT_TRUE(kept_cells.insert(key(pts[kept[k]])).second) << "two points kept in one cell";
    }
    EXPECT_EQ(kept_cells, all_cells) << "a cell lost all its points";
    // The first point of each cell is the one kept.
    std::set<std::pair<long, long>> seen;
    std::vector<int> first;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (seen.insert(key(pts[i])).second) first.push_back(static_cast<int>(i));
    EXPECT_EQ(kept, first);
  }
  EXPECT_TRUE(voxelSubsample({}, 0.1).empty());
}

TEST(ScanPoints, ConfigValidation) {
  ScanPointsConfig c;
  EXPECT_TRUE(c.validate().empty());
  c.min_range = -1.0;
  EXPECT_NE(c.validate().find("min_range"), std::string::npos);
  c = {};
  c.max_range = c.min_range;
  EXPECT_NE(c.validate().find("max_range"), std::string::npos);
  c = {};
  c.max_range = std::numeric_limits<double>::infinity();
  EXPECT_NE(c.validate().find("max_range"), std::string::npos);
}

}  // namespace
}  // namespace sparse_nav::core
