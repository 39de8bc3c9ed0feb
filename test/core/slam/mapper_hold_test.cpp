// New things in known free space wait (MapperConfig::hold_in_free_space, mapper_hold.cpp): a
// person walking through a place the robot has seen free leaves no map points, a box that stays
// joins the map, and exploring is not slowed: the walls are mapped as without the rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;
using testing::Segment;

struct MapCount {
  std::size_t near_thing = 0, near_walls = 0, held = 0;
};

/// Drives east along y = 1 and back along y = 4.7 (0.1 m steps, known poses as odometry); a
/// 0.4 m square stands at (4, 3) during scans [from, to).
MapCount drive(bool hold, int from, int to) {
  MapperConfig c;
  c.hold_in_free_space = hold;
  Mapper mapper(c);
  std::mt19937 rng(5);
  const std::vector<Segment> still = testing::roomWithTwoBoxes();
  std::vector<Segment> with_thing = still;
  testing::addBox(with_thing, {3.8, 2.8}, {4.2, 3.2});
  const std::vector<Pose2> path = testing::thereAndBack();
  int k = 0;
  for (const Pose2& p : path) {
    const auto& world = k >= from && k < to ? with_thing : still;
    mapper.processScan(testing::scanAt(world, p, 0.1 * k, rng), p);
    ++k;
  }
  MapCount r;
  r.held = mapper.counters().held;
  for (const auto& p : mapper.map().points()) {
    const Vec q = p.position;
    if (std::abs(q.x() - 4.0) < 0.35 && std::abs(q.y() - 3.0) < 0.35) ++r.near_thing;
    r.near_walls += testing::distanceToSegments(still, q) < 0.1;
  }
  return r;
}

TEST(MapperHold, APersonWalkingByLeavesNoPointsWhereTheRobotHadSeenFree) {
  // The place (4, 3) was seen free from the first 20 scans; then something is there for 3.
  const MapCount kept = drive(false, 20, 23);
  const MapCount held = drive(true, 20, 23);
  ASSERT_GT(kept.near_thing, 1u) << "without the rule the passer-by joins the map";
  EXPECT_EQ(held.near_thing, 0u);
  EXPECT_GT(held.held, 0u);
}

TEST(MapperHold, SomethingThatStaysJoinsTheMap) {
  // From scan 20 to the end: seen there longer than its place had been seen free.
  const MapCount held = drive(true, 20, 1000);
  EXPECT_GT(held.near_thing, 1u);
}

TEST(MapperHold, ExploringIsNotHeldBack) {
  // A box there from the start lies in space never seen free: it joins as without the rule, and
  // so do the walls.
  const MapCount kept = drive(false, 0, 1000);
  const MapCount held = drive(true, 0, 1000);
  EXPECT_NEAR(static_cast<double>(held.near_thing), static_cast<double>(kept.near_thing), 1.0);
  EXPECT_NEAR(static_cast<double>(held.near_walls), static_cast<double>(kept.near_walls),
              0.05 * static_cast<double>(kept.near_walls));
}

/// A person who stands beside the robot in a place it has watched for a long time: the robot
/// shuttles between x = 3.0 and 3.4 on y = 3 for `watch` scans, then a 0.4 m square stands at
/// (4.2, 3) (0.6-1 m away) for `stay` scans while it goes on, then leaves and the robot stays
/// for `after` scans. `forget_after` > 0: forgetting on, with that many views.
MapCount standBeside(int watch, int stay, int after = 20, int forget_after = 0) {
  MapperConfig c;
  c.hold_in_free_space = true;
  c.forget_seen_through = forget_after > 0;
  if (forget_after > 0) c.forget_after = forget_after;
  Mapper mapper(c);
  std::mt19937 rng(7);
  const std::vector<Segment> still = testing::roomWithTwoBoxes();
  std::vector<Segment> with_person = still;
  testing::addBox(with_person, {4.0, 2.8}, {4.4, 3.2});
  const int total = watch + stay + after;
  for (int k = 0; k < total; ++k) {
    const int phase = k % 8;  // 0.1 m steps, there and back
    const Pose2 p(3.0 + 0.1 * (phase <= 4 ? phase : 8 - phase), 3.0, 0.0);
    const bool there = k >= watch && k < watch + stay;
    mapper.processScan(testing::scanAt(there ? with_person : still, p, 0.1 * k, rng), p);
  }
  MapCount r;
  r.held = mapper.counters().held;
  for (const auto& p : mapper.map().points()) {
    const Vec q = p.position;
    if (std::abs(q.x() - 4.2) < 0.35 && std::abs(q.y() - 3.0) < 0.35) ++r.near_thing;
    r.near_walls += testing::distanceToSegments(still, q) < 0.1;
  }
  return r;
}

TEST(MapperHold, APersonStandingBesideTheRobotInAPlaceLongWatchedStaysOut) {
  // Near the robot a cell is crossed by several rays per scan: an 8-bit count of rays through
  // it and one of returns from it would both sit at 255 after a few seconds, and the person
  // (seen for 100 scans, after the place was seen open for 200) joined the map.
  const MapCount held = standBeside(200, 100);
  EXPECT_EQ(held.near_thing, 0u) << "seen there for half as long as its place was seen open";
  EXPECT_GT(held.held, 0u);
  // Seen there for longer than its place was open: it joins.
  const MapCount stays = standBeside(100, 300);
  EXPECT_GE(stays.near_thing, 1u);
}

TEST(MapperHold, WhatJoinedLeavesOnceItsCellIsSeenThroughByManyMoreRaysThanItReturned) {
  // The person stood there longer than the place had been open, so it joined; then it left and
  // the robot saw through its place for 200 scans. Views alone (forget_after 255: never reached
  // here) would keep it; the hold's balance, far below zero by then, lets it go.
  const MapCount joined = standBeside(100, 300, 0, 255);
  ASSERT_GE(joined.near_thing, 1u);
  const MapCount left = standBeside(100, 300, 200, 255);
  EXPECT_EQ(left.near_thing, 0u);
  // The room's walls stay: as many points as while the person was there (within a few).
  EXPECT_NEAR(static_cast<double>(left.near_walls), static_cast<double>(joined.near_walls), 3.0);
}

}  // namespace
}  // namespace sparse_nav::core
