// The controller's safety check and goal supervision (no ROS).
#include "sparse_nav/core/control/goal_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace sparse_nav::core::control {
namespace {

TEST(ObstacleAhead, CorridorGrowsWithSpeedAndFollowsTheDirection) {
  SafetyConfig c;
  c.footprint_margin = 0.05;
  c.stop_margin = 0.15;  // radius 0.25, decel 0.8
  const std::vector<Eigen::Vector2d> ahead{{0.55, 0.0}};
  EXPECT_FALSE(obstacleAhead(ahead, 0.0, c)) << "turning in place checks the footprint only";
  // reach at v = 0.1: 0.25 + max(0.1, 0.00625 + 0.15) = 0.406 m -> 0.55 m is outside.
  EXPECT_FALSE(obstacleAhead({{0.45, 0.0}}, 0.1, c));
  EXPECT_TRUE(obstacleAhead({{0.40, 0.0}}, 0.1, c));
  // At 0.5 m/s the braking distance is 0.156 m: reach 0.25 + 0.306 = 0.556 m.
  EXPECT_TRUE(obstacleAhead({{0.55, 0.0}}, 0.5, c));
  EXPECT_FALSE(obstacleAhead({{0.57, 0.0}}, 0.5, c));
  // Backwards: the same corridor behind.
  EXPECT_TRUE(obstacleAhead({{-0.40, 0.0}}, -0.1, c));
  EXPECT_FALSE(obstacleAhead({{0.40, 0.0}}, -0.1, c));
}

TEST(ObstacleAhead, SidewaysOnlyWithinTheFootprintWidth) {
  SafetyConfig c;
  c.footprint_margin = 0.05;
  c.stop_margin = 0.15;
  EXPECT_TRUE(obstacleAhead({{0.35, 0.29}}, 0.3, c));
  EXPECT_FALSE(obstacleAhead({{0.35, 0.31}}, 0.3, c));
  EXPECT_TRUE(obstacleAhead({{0.0, 0.29}}, 0.0, c)) << "inside the footprint disc";
  EXPECT_FALSE(obstacleAhead({{std::nan(""), 0.0}}, 0.3, c)) << "non-finite points are ignored";
  EXPECT_FALSE(obstacleAhead({}, 0.3, c));
}

TEST(ObstacleOnPath, OnlyReturnsNearTheStretchAheadCount) {
  // An L-shaped path: east 2 m, then north 2 m; the robot at its start.
  const std::vector<Eigen::Vector2d> path{{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}};
  const Eigen::Vector2d robot(0.0, 0.05);
  Eigen::Vector2d hit;
  EXPECT_TRUE(obstacleOnPath({{1.0, 0.1}}, robot, path, 1.5, 0.25, &hit));
  EXPECT_EQ(hit, Eigen::Vector2d(1.0, 0.1));
  EXPECT_FALSE(obstacleOnPath({{1.0, 0.4}}, robot, path, 1.5, 0.25)) << "beside the path";
  EXPECT_FALSE(obstacleOnPath({{1.8, 0.0}}, robot, path, 1.5, 0.25)) << "beyond the stretch";
  // Around the corner: 2.5 m of path reach 0.5 m up the second leg.
  EXPECT_TRUE(obstacleOnPath({{2.1, 0.4}}, robot, path, 2.5, 0.25));
  EXPECT_FALSE(obstacleOnPath({{2.1, 0.8}}, robot, path, 2.5, 0.25));
  // Behind the robot does not count; a robot off the path checks its way back to it.
  EXPECT_FALSE(obstacleOnPath({{-0.5, 0.0}}, robot, path, 1.5, 0.25));
  EXPECT_TRUE(obstacleOnPath({{0.5, 0.5}}, {0.5, 1.0}, path, 0.5, 0.25));
  EXPECT_FALSE(obstacleOnPath({{0.5, 0.5}}, robot, {}, 1.0, 0.25)) << "no path";
  EXPECT_FALSE(obstacleOnPath({{0.0, 0.25}}, robot, path, 1.5, 0.25)) << "beside the robot";
}

TEST(RemainingPathLength, AlongTheLegsFromTheProjection) {
  const std::vector<Eigen::Vector2d> path{{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}};
  EXPECT_NEAR(remainingPathLength(path, {0.0, 0.0}), 4.0, 1e-12);
  EXPECT_NEAR(remainingPathLength(path, {1.0, 0.3}), 0.3 + 1.0 + 2.0, 1e-12);
  EXPECT_NEAR(remainingPathLength(path, {2.0, 1.5}), 0.5, 1e-12);
  EXPECT_NEAR(remainingPathLength({{1.0, 1.0}}, {0.0, 0.0}), std::sqrt(2.0), 1e-12);
  EXPECT_EQ(remainingPathLength({}, {0.0, 0.0}), 0.0);
}

TEST(SafetyConfig, ValidateNamesTheField) {
  SafetyConfig c;
  EXPECT_EQ(c.validate(), "");
  c.robot_radius = 0.0;
  EXPECT_NE(c.validate().find("robot_radius"), std::string::npos);
  c = SafetyConfig();
  c.max_deceleration = -1.0;
  EXPECT_NE(c.validate().find("max_deceleration"), std::string::npos);
}

TEST(GoalSupervisor, AbortsWithoutProgress) {
  SupervisorConfig c;
  c.progress_timeout = 5.0;
  GoalSupervisor s(c);
  s.start(0.0);
  double t = 0.0;
  for (; t < 4.0; t += 0.1)
    EXPECT_EQ(s.update(t, 3.0 - 0.1 * t, 0.0, false), SupervisorVerdict::kContinue);
  // Stuck at 2.6 m from now on: abort 5 s after the last progress.
  SupervisorVerdict v = SupervisorVerdict::kContinue;
  for (; t < 20.0 && v == SupervisorVerdict::kContinue; t += 0.1) v = s.update(t, 2.6, 0.0, false);
  EXPECT_EQ(v, SupervisorVerdict::kAbortNoProgress);
  EXPECT_GT(t, 8.5);
  EXPECT_LT(t, 9.5);
}

TEST(GoalSupervisor, TurningInPlaceIsProgress) {
  SupervisorConfig c;
  c.progress_timeout = 2.0;
  GoalSupervisor s(c);
  s.start(0.0);
  for (double t = 0.0; t < 6.0; t += 0.1)
    EXPECT_EQ(s.update(t, 0.05, 3.0 - 0.5 * t, false), SupervisorVerdict::kContinue) << t;
}

// A replan round a box gives a path longer than what was left of the old one: driving it is
// progress (the warehouse closed loop with boxes aborted 11 of 50 goals "no progress" without).
TEST(GoalSupervisor, ALongerNewPathIsProgressAlongIt) {
  SupervisorConfig c;
  c.progress_timeout = 5.0;
  const auto run = [&](bool tell_new_path) {
    GoalSupervisor s(c);
    s.start(0.0);
    double t = 0.0;
    for (; t < 2.0; t += 0.1) s.update(t, 4.0 - 0.5 * t, 0.0, false);  // 3 m left
    if (tell_new_path) s.newPath(t);
    // The detour: 12 m left, falling at 0.5 m/s for 10 s (still above the old 3 m).
    SupervisorVerdict v = SupervisorVerdict::kContinue;
    for (const double t0 = t; t < t0 + 10.0 && v == SupervisorVerdict::kContinue; t += 0.1)
      v = s.update(t, 12.0 - 0.5 * (t - t0), 0.0, false);
    return v;
  };
  EXPECT_EQ(run(true), SupervisorVerdict::kContinue);
  EXPECT_EQ(run(false), SupervisorVerdict::kAbortNoProgress);  // what it did before
}

TEST(GoalSupervisor, ReplansWhileBlockedThenAborts) {
  SupervisorConfig c;
  c.blocked_timeout = 3.0;
  c.replan_period = 1.0;
  c.progress_timeout = 2.0;  // shorter than blocked_timeout: blocked must not count as no progress
  GoalSupervisor s(c);
  s.start(0.0);
  EXPECT_EQ(s.update(0.0, 2.0, 0.0, false), SupervisorVerdict::kContinue);
  EXPECT_EQ(s.update(0.1, 2.0, 0.0, true), SupervisorVerdict::kReplan) << "at once";
  int replans = 0;
  SupervisorVerdict v = SupervisorVerdict::kContinue;
  double t = 0.2;
  for (; t < 10.0; t += 0.05) {
    v = s.update(t, 2.0, 0.0, true);
    if (v == SupervisorVerdict::kReplan) ++replans;
    if (v != SupervisorVerdict::kContinue && v != SupervisorVerdict::kReplan) break;
  }
  EXPECT_EQ(v, SupervisorVerdict::kAbortBlocked);
  EXPECT_NEAR(t, 3.1, 0.06);
  EXPECT_EQ(replans, 2);  // at 1.1 s and 2.1 s
}

TEST(GoalSupervisor, UnblockingResetsTheBlockedClock) {
  SupervisorConfig c;
  c.blocked_timeout = 1.0;
  GoalSupervisor s(c);
  s.start(0.0);
  s.update(0.0, 2.0, 0.0, true);
  EXPECT_NE(s.update(0.9, 2.0, 0.0, true), SupervisorVerdict::kAbortBlocked);
  EXPECT_EQ(s.update(1.0, 1.5, 0.0, false), SupervisorVerdict::kContinue);
  EXPECT_EQ(s.update(1.1, 1.5, 0.0, true), SupervisorVerdict::kReplan);
  EXPECT_NE(s.update(2.0, 1.5, 0.0, true), SupervisorVerdict::kAbortBlocked);
  EXPECT_EQ(s.update(2.2, 1.5, 0.0, true), SupervisorVerdict::kAbortBlocked);
}

TEST(GoalSupervisor, RejectsBadConfig) {
  SupervisorConfig c;
  c.blocked_timeout = 0.0;
  EXPECT_THROW(GoalSupervisor{c}, std::invalid_argument);
  EXPECT_NE(c.validate().find("blocked_timeout"), std::string::npos);
}

}  // namespace
}  // namespace sparse_nav::core::control
