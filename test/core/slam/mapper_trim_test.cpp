// Mapper::trimTrajectory (issue 17: bounded memory in long localization runs): drops the oldest
// entries (the map keeps every point; nothing else indexes the trajectory).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using testing::Segment;

std::vector<Segment> room() {
  std::vector<Segment> w;
  testing::addBox(w, {-3.0, -2.0}, {4.0, 3.0});
  testing::addBox(w, {0.5, 0.5}, {1.0, 1.2});  // a pillar: not symmetric
  return w;
}

/// `n` scans standing still at the origin, turning slowly (odometry exact).
void drive(Mapper& mapper, int n, int first = 0) {
  const std::vector<Segment> w = room();
  std::mt19937 rng(7);
  for (int i = first; i < first + n; ++i) {
    const Pose2 pose(0.0, 0.0, 0.01 * i);
    mapper.processScan(testing::scanAt(w, pose, 0.1 * i, rng), pose);
  }
}

TEST(MapperTrim, MappingTrimsOnlyTheRecordNotTheMap) {
  // Nothing indexes the trajectory any more (the online back end keeps its own record): a trim
  // drops the oldest entries and leaves the map as it was.
  Mapper mapper{MapperConfig()};
  drive(mapper, 30);
  ASSERT_EQ(mapper.trajectory().size(), 30u);
  const std::size_t points = mapper.map().size();
  EXPECT_EQ(mapper.trimTrajectory(10), 20u);
  EXPECT_EQ(mapper.trajectory().size(), 10u);
  EXPECT_EQ(mapper.map().size(), points);
}

TEST(MapperTrim, LocalizationKeepsTheNewestAndTracksOn) {
  Mapper mapping{MapperConfig()};
  drive(mapping, 20);
  Mapper loc{MapperConfig()};
  loc.loadSnapshot(mapping.snapshot());
  loc.setPose(Pose2(0.0, 0.0, 0.0), Pose2(0.0, 0.0, 0.0));
  drive(loc, 40);
  ASSERT_EQ(loc.trajectory().size(), 40u);
  const Pose2 newest = loc.trajectory().back();
  EXPECT_EQ(loc.trimTrajectory(40), 0u);
  EXPECT_EQ(loc.trimTrajectory(15), 25u);
  ASSERT_EQ(loc.trajectory().size(), 15u);
  EXPECT_EQ(loc.trajectory().back().x, newest.x);
  EXPECT_EQ(loc.trajectory().back().yaw, newest.yaw);
  // Tracking goes on after a trim: the next scans are still registered at the truth.
  drive(loc, 5, 40);
  ASSERT_EQ(loc.trajectory().size(), 20u);
  EXPECT_NEAR(loc.trajectory().back().yaw, 0.01 * 44, 0.01);
  EXPECT_NEAR(loc.trajectory().back().x, 0.0, 0.03);
}

}  // namespace
}  // namespace sparse_nav::core
