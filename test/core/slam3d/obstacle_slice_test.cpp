// The 2D obstacle slice of a 3D map: the height band, the projection to z = 0, the exact 2D
// eps_D rule, incremental updates that equal one update of the whole map, and bad configs.

#include "sparse_nav/core/slam3d/obstacle_slice.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

namespace sparse_nav::core {
namespace {

SparsePointMap3 mapOf(const std::vector<Eigen::Vector3d>& points, double eps) {
  SparsePointMap3::Config c;
  c.eps_d = eps;
  SparsePointMap3 map(c);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (const auto& p : points) map.insert(p, p, zero, 0);
  return map;
}

/// A room's walls (4 x 3 m, 2.5 m high), its floor and a table top at 0.8 m.
std::vector<Eigen::Vector3d> roomPoints() {
  std::vector<Eigen::Vector3d> out;
  for (double z = 0.0; z <= 2.5; z += 0.1) {
    for (double x = 0.0; x <= 4.0; x += 0.1) {
      out.emplace_back(x, 0.0, z);
      out.emplace_back(x, 3.0, z);
    }
    for (double y = 0.0; y <= 3.0; y += 0.1) {
      out.emplace_back(0.0, y, z);
      out.emplace_back(4.0, y, z);
    }
  }
  for (double x = 0.2; x < 3.8; x += 0.1)
    for (double y = 0.2; y < 2.8; y += 0.1) out.emplace_back(x, y, 0.0);  // floor
  for (double x = 1.5; x < 2.5; x += 0.1)
    for (double y = 1.0; y < 2.0; y += 0.1) out.emplace_back(x, y, 0.8);  // table top
  return out;
}

TEST(ObstacleSlice, KeepsTheBandProjectedAndThinnedByEps) {
  ObstacleSliceConfig config;
  config.min_height = 0.1;
  config.max_height = 1.5;
  config.eps_d = 0.2;
  const SparsePointMap3 map = mapOf(roomPoints(), 0.1);
  ObstacleSlice slice(config);
  const std::size_t added = slice.update(map);
  const std::vector<Eigen::Vector2d> pts = slice.points();
  ASSERT_EQ(added, pts.size());
  ASSERT_GT(pts.size(), 50u);
  bool table = false;
  for (const auto& p : pts) {
    // The walls are in the band; the floor (z = 0) is not.
    const bool on_wall = std::abs(p.x()) < 1e-9 || std::abs(p.x() - 4.0) < 1e-9 ||
                         std::abs(p.y()) < 1e-9 || std::abs(p.y() - 3.0) < 1e-9;
    const bool on_table = p.x() > 1.45 && p.x() < 2.55 && p.y() > 0.95 && p.y() < 2.05;
    EXPECT_TRUE(on_wall || on_table) << p.transpose();
    table = table || on_table;
  }
  EXPECT_TRUE(table) << "the table top at 0.8 m is in the band";
  // The 2D eps rule, brute force.
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = i + 1; j < pts.size(); ++j)
      ASSERT_GE((pts[i] - pts[j]).norm(), config.eps_d) << i << " " << j;
  // Every map point of the band has a slice point within eps_d (nothing dropped wrongly).
  for (const auto& m : map.points()) {
    if (m.position.z() < config.min_height || m.position.z() > config.max_height) continue;
    double best = 1e9;
    for (const auto& p : pts) best = std::min(best, (p - m.position.head<2>()).norm());
    ASSERT_LT(best, config.eps_d) << m.position.transpose();
  }
}

TEST(ObstacleSlice, LowBandLeavesOutTheTableTop) {
  ObstacleSliceConfig config;
  config.max_height = 0.5;
  ObstacleSlice slice(config);
  slice.update(mapOf(roomPoints(), 0.1));
  for (const auto& p : slice.points())
    EXPECT_FALSE(p.x() > 1.45 && p.x() < 2.55 && p.y() > 0.95 && p.y() < 2.05) << p.transpose();
}

TEST(ObstacleSlice, IncrementalUpdatesEqualOneUpdate) {
  const std::vector<Eigen::Vector3d> all = roomPoints();
  SparsePointMap3::Config c;
  c.eps_d = 0.1;
  SparsePointMap3 growing(c);
  ObstacleSlice incremental;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < all.size(); ++i) {
    growing.insert(all[i], all[i], zero, 0);
    if (i % 97 == 0) incremental.update(growing);
  }
  incremental.update(growing);
  ObstacleSlice once;
  once.update(growing);
  const auto a = incremental.points(), b = once.points();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
  // A second update without new map points adds nothing; reset() starts over.
  EXPECT_EQ(once.update(growing), 0u);
  once.reset();
  EXPECT_EQ(once.size(), 0u);
  EXPECT_EQ(once.update(growing), b.size());
}

TEST(ObstacleSlice, RefusesBadConfigs) {
  ObstacleSliceConfig c;
  c.min_height = 1.0;
  c.max_height = 1.0;
  EXPECT_NE(c.validate().find("max_height"), std::string::npos);
  EXPECT_THROW(ObstacleSlice{c}, std::invalid_argument);
  c = ObstacleSliceConfig();
  c.eps_d = 0.0;
  EXPECT_NE(c.validate().find("eps_d"), std::string::npos);
  c = ObstacleSliceConfig();
  c.min_height = std::nan("");
  EXPECT_FALSE(c.validate().empty());
  EXPECT_TRUE(ObstacleSliceConfig().validate().empty());
}

}  // namespace
}  // namespace sparse_nav::core
