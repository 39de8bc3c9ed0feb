// The narrow-passage fallback (core/planner/narrow_passages).
#include "sparse_nav/core/planner/narrow_passages.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "planner_fixtures.hpp"

namespace sparse_nav::core {
namespace {

using test::addWall;
using test::twoRooms;

VoronoiPlannerConfig marginConfig(double safety_margin) {
  VoronoiPlannerConfig c = test::plannerConfig(0.25);
  c.safety_margin = safety_margin;
  return c;
}

/// Two 5 x 5 m rooms whose wall at x = 5 has a door of width `narrow` centred at y = 3.5 and
/// one of width `wide` centred at y = 1.2.
std::vector<Eigen::Vector2d> twoRoomsTwoDoors(double narrow, double wide) {
  std::vector<Eigen::Vector2d> sites;
  test::addBox(sites, 0.0, 0.0, 10.0, 5.0, 0.05);
  // Wall at x = 5 with the narrow door centred at y = 3.5 and the wide one at y = 1.2.
  addWall(sites, {5.0, 0.0}, {5.0, 1.2 - wide / 2}, 0.05);
  addWall(sites, {5.0, 1.2 + wide / 2}, {5.0, 3.5 - narrow / 2}, 0.05);
  addWall(sites, {5.0, 3.5 + narrow / 2}, {5.0, 5.0}, 0.05);
  return sites;
}

TEST(NarrowPassagePlanner, ADoorNarrowerThanTheMarginIsDrivenWhenItIsTheOnlyWay) {
  // radius 0.25 + margin 0.15 = 0.40 m demanded; the door gives 0.35 m.
  auto map = std::make_shared<const VoronoiPlanner>(twoRooms(0.7), marginConfig(0.15));
  ASSERT_EQ(map->plan({2.5, 2.5}, {7.5, 2.5}).status, PlanStatus::kNoPath);

  const NarrowPassagePlanner passages(map, 0.05);  // 0.30 m demanded
  const PassagePlan p = passages.plan({2.5, 2.5}, {7.5, 2.5}, {}, LiveObstaclePlannerConfig{});
  ASSERT_TRUE(p.result.ok()) << p.result.reason;
  EXPECT_TRUE(p.narrow);
  EXPECT_NE(p.full_margin_failure.find("no_path"), std::string::npos) << p.full_margin_failure;
  EXPECT_GE(p.result.min_clearance, 0.25);
  EXPECT_LE(p.result.min_clearance, 0.35 + 1e-9);  // through the door
  EXPECT_DOUBLE_EQ(passages.narrowPlanner()->config().safety_margin, 0.05);
  EXPECT_EQ(p.planner, passages.narrowPlanner());  // the graph the plan is on

  // Off (the margin equal to safety_margin): the full margin's answer.
  const NarrowPassagePlanner off(map, 0.15);
  EXPECT_FALSE(off.enabled());
  const PassagePlan q = off.plan({2.5, 2.5}, {7.5, 2.5}, {}, LiveObstaclePlannerConfig{});
  EXPECT_EQ(q.result.status, PlanStatus::kNoPath);
  EXPECT_FALSE(q.narrow);
  EXPECT_EQ(off.narrowPlanner(), nullptr);
}

TEST(NarrowPassagePlanner, TheWideWayWinsWhereOneExists) {
  // A 0.7 m door on the straight line and a 1.2 m door 2.3 m to the side.
  auto map = std::make_shared<const VoronoiPlanner>(twoRoomsTwoDoors(0.7, 1.2), marginConfig(0.15));
  const NarrowPassagePlanner passages(map, 0.05);
  const PassagePlan p = passages.plan({2.5, 3.5}, {7.5, 3.5}, {}, LiveObstaclePlannerConfig{});
  ASSERT_TRUE(p.result.ok()) << p.result.reason;
  EXPECT_FALSE(p.narrow);
  EXPECT_GE(p.result.min_clearance, 0.40 - 1e-9);  // the wide door, not the short narrow one
  // The narrow graph alone would take the short way through the narrow door.
  const PlanResult n = passages.narrowPlanner()->plan({2.5, 3.5}, {7.5, 3.5});
  ASSERT_TRUE(n.ok()) << n.reason;
  EXPECT_LT(n.length, p.result.length - 1.0);
}

TEST(NarrowPassagePlanner, NotTriedForFailuresANarrowGraphCannotMend) {
  auto map = std::make_shared<const VoronoiPlanner>(twoRooms(0.7), marginConfig(0.15));
  const NarrowPassagePlanner passages(map, 0.05);
  // A goal in the wall: in collision at any margin.
  const PassagePlan p = passages.plan({2.5, 2.5}, {5.0, 1.0}, {}, LiveObstaclePlannerConfig{});
  EXPECT_EQ(p.result.status, PlanStatus::kGoalInCollision);
  EXPECT_FALSE(p.narrow);
  EXPECT_TRUE(p.full_margin_failure.empty());
  EXPECT_FALSE(NarrowPassagePlanner::mayBeNarrow(PlanStatus::kGoalOutsideMap));
  EXPECT_TRUE(NarrowPassagePlanner::mayBeNarrow(PlanStatus::kGoalNotConnectable));
}

TEST(NarrowPassagePlanner, RefusesAMarginOutsideZeroToTheSafetyMargin) {
  auto map = std::make_shared<const VoronoiPlanner>(twoRooms(0.7), marginConfig(0.15));
  EXPECT_THROW(NarrowPassagePlanner(map, 0.2), std::invalid_argument);
  EXPECT_THROW(NarrowPassagePlanner(map, -0.01), std::invalid_argument);
  EXPECT_THROW(NarrowPassagePlanner(nullptr, 0.05), std::invalid_argument);
}

}  // namespace
}  // namespace sparse_nav::core
