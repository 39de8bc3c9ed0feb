// The navigation state machine (no ROS): following, the safety stop, replanning round an
// obstacle, the recovery ladder, stale poses and action goals, on a kinematic unicycle.
#include "sparse_nav/core/control/navigation_executor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace sparse_nav::core::control {
namespace {

constexpr double kDt = 0.05;

/// A unicycle that follows the commands exactly, a 360-degree "laser" that sees disc obstacles
/// (their centres, as returns) and walls given as points, all in the map frame.
struct World {
  Pose2 pose;
  std::vector<Eigen::Vector2d> obstacles;  ///< map frame
  double t = 0.0;
  double min_clearance = 1e9;  ///< nearest approach of the robot's centre to an obstacle

  std::vector<Eigen::Vector2d> scan() const {
    std::vector<Eigen::Vector2d> out;
    for (const auto& o : obstacles)
      if ((o - pose.translation()).norm() < 8.0) out.push_back(pose.inverse().transform(o));
    return out;
  }
  void move(const VelocityCommand& c) {
    pose.x += c.v * std::cos(pose.yaw) * kDt;
    pose.y += c.v * std::sin(pose.yaw) * kDt;
    pose.yaw = normalizeAngle(pose.yaw + c.w * kDt);
    t += kDt;
    for (const auto& o : obstacles)
      min_clearance = std::min(min_clearance, (o - pose.translation()).norm());
  }
};

std::vector<PathPoint> straight(double x0, double x1, double y = 0.0) {
  std::vector<PathPoint> p;
  for (double x = x0; x <= x1 + 1e-9; x += 0.25) p.push_back({x, y});
  return p;
}

struct DriveLog {
  NavigationOutcome outcome = NavigationOutcome::kNone;
  std::string text;
  std::vector<std::string> statuses;  ///< every status the executor went through, in order
  int plan_requests = 0;
  int clears = 0;
};

/// Steps until an outcome or `seconds`; `planner` answers each plan request.
template <class Planner>
DriveLog drive(NavigationExecutor& ex, World& w, double seconds, Planner planner) {
  DriveLog run;
  const double end = w.t + seconds;
  while (w.t < end) {
    ex.updateScan(w.scan(), w.t);
    NavigationStep s = ex.step(w.t, w.pose, w.t);
    if (s.status_changed) run.statuses.push_back(ex.status());
    if (s.clear_obstacles) ++run.clears;
    if (s.request_plan) {
      ++run.plan_requests;
      std::string error;
      const std::vector<PathPoint> path = planner(w, error);
      const NavigationStep p = ex.planResult(path, error, w.t);
      if (p.outcome != NavigationOutcome::kNone) {
        run.outcome = p.outcome;
        run.text = p.outcome_text;
        return run;
      }
    }
    if (s.publish) w.move(s.command);
    if (s.outcome != NavigationOutcome::kNone) {
      run.outcome = s.outcome;
      run.text = s.outcome_text;
      return run;
    }
  }
  return run;
}

auto noPlan = [](const World&, std::string& error) {
  error = "no path";
  return std::vector<PathPoint>{};
};

bool contains(const std::vector<std::string>& v, const std::string& prefix) {
  for (const auto& s : v)
    if (s.rfind(prefix, 0) == 0) return true;
  return false;
}

TEST(NavigationExecutor, FollowsAPathOntoTheGoalPoseThenPublishesNothing) {
  NavigationExecutor ex{NavigationExecutorConfig{}};
  World w;
  ASSERT_EQ(ex.followPath(straight(0.0, 3.0), Pose2(3.0, 0.0, M_PI / 2), w.t), "");
  const DriveLog run = drive(ex, w, 40.0, noPlan);
  ASSERT_EQ(run.outcome, NavigationOutcome::kSucceeded) << run.text;
  EXPECT_NEAR(w.pose.x, 3.0, 0.1);
  EXPECT_NEAR(w.pose.yaw, M_PI / 2, 0.09);
  EXPECT_EQ(run.plan_requests, 0);
  EXPECT_FALSE(ex.active());
  // Stopped exactly at success, so the next step publishes nothing (teleop may drive).
  EXPECT_FALSE(ex.step(w.t + kDt, w.pose, w.t + kDt).publish);
}

TEST(NavigationExecutor, StopsForAnObstacleReplansAtOnceAndTakesTheDetour) {
  NavigationExecutor ex{NavigationExecutorConfig{}};
  World w;
  w.obstacles = {{2.0, 0.0}};
  ASSERT_EQ(ex.followPath(straight(0.0, 4.0), Pose2(4.0, 0.0, 0.0), w.t), "");
  // The planner knows the obstacle and goes round it 0.8 m to the side.
  auto detour = [](const World& world, std::string&) {
    return std::vector<PathPoint>{{world.pose.x, world.pose.y}, {1.6, 0.8}, {2.4, 0.8}, {4.0, 0.0}};
  };
  const DriveLog run = drive(ex, w, 60.0, detour);
  ASSERT_EQ(run.outcome, NavigationOutcome::kSucceeded) << run.text;
  EXPECT_GE(run.plan_requests, 1);
  EXPECT_TRUE(contains(run.statuses, "blocked: waiting")) << "it stopped first";
  EXPECT_GT(w.min_clearance, 0.25 + 0.1) << "never within robot_radius + stop_margin";
}

TEST(NavigationExecutor, RecoveryLadderInOrderThenAbortsBlocked) {
  NavigationExecutorConfig c;
  c.supervisor.blocked_timeout = 6.0;
  NavigationExecutor ex{c};
  World w;
  w.obstacles = {{2.5, 0.0}};
  // Drives 1.5 m or so before the obstacle stops it: the trail behind allows the back-up.
  ASSERT_EQ(ex.followPath(straight(0.0, 4.0), Pose2(4.0, 0.0, 0.0), w.t), "");
  const DriveLog run = drive(ex, w, 120.0, noPlan);
  ASSERT_EQ(run.outcome, NavigationOutcome::kAborted);
  EXPECT_EQ(run.text.rfind("blocked", 0), 0u) << run.text;
  // Each behaviour, in this order.
  const std::vector<std::string> order{"blocked: waiting", "recovery: backing up",
                                       "recovery: rotating", "recovery: cleared live obstacles",
                                       "recovery: replanning"};
  std::size_t at = 0;
  for (const auto& s : run.statuses)
    if (at < order.size() && s.rfind(order[at], 0) == 0) ++at;
  EXPECT_EQ(at, order.size()) << "statuses out of order or missing";
  EXPECT_EQ(run.clears, 1);
  EXPECT_GT(w.min_clearance, 0.35) << "never into the obstacle";
  EXPECT_LT(w.pose.x, 2.5 - 0.35 - 0.2) << "it backed up from where it stopped";
}

TEST(NavigationExecutor, NeverBacksUpIntoSomethingBehindOrOffTheTrail) {
  NavigationExecutorConfig c;
  c.supervisor.blocked_timeout = 4.0;
  {
    // Blocked at once, before driving: no trail behind, so no back-up (a front laser would
    // not know what is there).
    NavigationExecutor ex{c};
    World w;
    w.obstacles = {{0.5, 0.0}};
    ASSERT_EQ(ex.followPath(straight(0.0, 3.0), Pose2(3.0, 0.0, 0.0), w.t), "");
    const DriveLog run = drive(ex, w, 60.0, noPlan);
    EXPECT_FALSE(contains(run.statuses, "recovery: backing up"));
    EXPECT_TRUE(contains(run.statuses, "recovery: rotating"));
    EXPECT_EQ(run.outcome, NavigationOutcome::kAborted);
    EXPECT_GT(w.pose.x, -0.02) << "it did not move backwards";
  }
  {
    // A trail behind, but a return in the corridor behind (someone stepped in): no back-up.
    NavigationExecutor ex{c};
    World w;
    w.obstacles = {{2.5, 0.0}};
    ASSERT_EQ(ex.followPath(straight(0.0, 4.0), Pose2(4.0, 0.0, 0.0), w.t), "");
    bool placed = false;
    DriveLog run;
    const double end = w.t + 60.0;
    while (w.t < end && run.outcome == NavigationOutcome::kNone) {
      if (!placed && ex.state() == NavigationState::kBlocked) {
        w.obstacles.push_back({w.pose.x - 0.5, 0.0});
        placed = true;
      }
      ex.updateScan(w.scan(), w.t);
      const NavigationStep s = ex.step(w.t, w.pose, w.t);
      if (s.status_changed) run.statuses.push_back(ex.status());
      if (s.publish) w.move(s.command);
      run.outcome = s.outcome;
    }
    EXPECT_TRUE(placed);
    EXPECT_FALSE(contains(run.statuses, "recovery: backing up"));
    EXPECT_GT(w.min_clearance, 0.3);
  }
}

TEST(NavigationExecutor, AWaitingPersonWhoWalksOnNeedsNoRecovery) {
  NavigationExecutor ex{NavigationExecutorConfig{}};
  World w;
  w.obstacles = {{1.5, 0.0}};
  ASSERT_EQ(ex.followPath(straight(0.0, 3.0), Pose2(3.0, 0.0, 0.0), w.t), "");
  DriveLog run;
  bool gone = false;
  double blocked_at = -1.0;
  const double end = w.t + 60.0;
  while (w.t < end && run.outcome == NavigationOutcome::kNone) {
    // The person leaves 1 s after the robot stopped (within wait_time).
    if (ex.state() == NavigationState::kBlocked && blocked_at < 0.0) blocked_at = w.t;
    if (!gone && blocked_at >= 0.0 && w.t > blocked_at + 1.0) {
      w.obstacles.clear();
      gone = true;
    }
    ex.updateScan(w.scan(), w.t);
    const NavigationStep s = ex.step(w.t, w.pose, w.t);
    if (s.status_changed) run.statuses.push_back(ex.status());
    if (s.request_plan) ex.planResult({}, "no path", w.t);
    if (s.publish) w.move(s.command);
    run.outcome = s.outcome;
  }
  EXPECT_TRUE(gone);
  EXPECT_EQ(run.outcome, NavigationOutcome::kSucceeded);
  EXPECT_FALSE(contains(run.statuses, "recovery:"));
}

TEST(NavigationExecutor, PastBlockedTimeoutEachRecoveryStillGetsItsWaitTime) {
  // blocked_timeout runs out during the rotation; the person in the way leaves 1 s after the
  // live obstacles were cleared. The rest of the ladder (replan) must not be rushed through:
  // the robot goes on and reaches the goal.
  NavigationExecutorConfig c;
  c.supervisor.blocked_timeout = 3.0;
  NavigationExecutor ex{c};
  World w;
  w.obstacles = {{1.5, 0.0}};
  ASSERT_EQ(ex.followPath(straight(0.0, 3.0), Pose2(3.0, 0.0, 0.0), w.t), "");
  DriveLog run;
  double cleared_at = -1.0;
  const double end = w.t + 90.0;
  while (w.t < end && run.outcome == NavigationOutcome::kNone) {
    if (cleared_at >= 0.0 && w.t > cleared_at + 1.0) w.obstacles.clear();
    ex.updateScan(w.scan(), w.t);
    const NavigationStep s = ex.step(w.t, w.pose, w.t);
    if (s.status_changed) run.statuses.push_back(ex.status());
    if (s.clear_obstacles && cleared_at < 0.0) cleared_at = w.t;
    if (s.request_plan) ex.planResult({}, "no path", w.t);
    if (s.publish) w.move(s.command);
    run.outcome = s.outcome;
  }
  ASSERT_GE(cleared_at, 0.0) << "the ladder never reached clear_obstacles";
  EXPECT_EQ(run.outcome, NavigationOutcome::kSucceeded);
  EXPECT_TRUE(contains(run.statuses, "recovery: rotating"));
}

TEST(NavigationExecutor, SlowerNearAMovingObstacleFullSpeedWithout) {
  NavigationExecutor ex{NavigationExecutorConfig{}};
  World w;
  ASSERT_EQ(ex.followPath(straight(0.0, 8.0), Pose2(8.0, 0.0, 0.0), w.t), "");
  double fastest_near = 0.0, fastest_far = 0.0;
  bool slowed_event = false;
  for (int i = 0; i < 800 && ex.active(); ++i) {
    // A person walks 1 m beside the path, keeping level with the robot from x = 3 to 5.
    const bool near = w.pose.x > 3.0 && w.pose.x < 5.0;
    if (near) ex.updateMovingObstacles({{w.pose.x, 1.0}}, w.t);
    ex.updateScan(w.scan(), w.t);
    const NavigationStep s = ex.step(w.t, w.pose, w.t);
    for (const auto& e : s.events)
      slowed_event = slowed_event || e.text.rfind("a moving obstacle", 0) == 0;
    if (near && w.pose.x > 3.5) fastest_near = std::max(fastest_near, s.command.v);
    if (w.pose.x > 6.5 && w.pose.x < 7.0) fastest_far = std::max(fastest_far, s.command.v);
    w.move(s.command);
  }
  EXPECT_TRUE(slowed_event);
  EXPECT_LE(fastest_near, 0.25 + 1e-9);
  EXPECT_GT(fastest_far, 0.4) << "full speed again once the person is forgotten (timeout)";
}

TEST(NavigationExecutor, StalePoseRampsDownAndKeepsTheGoal) {
  NavigationExecutor ex{NavigationExecutorConfig{}};
  World w;
  ASSERT_EQ(ex.followPath(straight(0.0, 3.0), Pose2(3.0, 0.0, 0.0), w.t), "");
  for (int i = 0; i < 40; ++i) {  // 2 s of driving
    ex.updateScan(w.scan(), w.t);
    w.move(ex.step(w.t, w.pose, w.t).command);
  }
  ASSERT_GT(w.pose.x, 0.3);
  const double stamp = w.t;  // the pose stops coming
  VelocityCommand last{1.0, 0.0};
  for (int i = 0; i < 40; ++i) {
    ex.updateScan(w.scan(), w.t);
    const NavigationStep s = ex.step(w.t, w.pose, stamp);
    EXPECT_LE(std::abs(s.command.v), std::abs(last.v) + 1e-12) << "ramps down, never up";
    last = s.command;
    w.move(s.command);
  }
  EXPECT_EQ(last.v, 0.0);
  EXPECT_EQ(ex.state(), NavigationState::kStale);
  EXPECT_EQ(ex.status(), "stale pose: stopped");
  EXPECT_GT(ex.staleCycles(), 0u);
  const DriveLog run = drive(ex, w, 40.0, noPlan);  // the pose is back
  EXPECT_EQ(run.outcome, NavigationOutcome::kSucceeded);
}

TEST(NavigationExecutor, ActionGoalAsksForItsPlanOnceAndAbortsWhenThereIsNone) {
  NavigationExecutor ex{NavigationExecutorConfig{}};
  World w;
  ex.startGoal(Pose2(2.0, 0.0, 0.0), w.t);
  EXPECT_EQ(ex.state(), NavigationState::kWaitingForPlan);
  NavigationStep s = ex.step(w.t, w.pose, w.t);
  EXPECT_TRUE(s.request_plan);
  EXPECT_FALSE(ex.step(w.t + kDt, w.pose, w.t + kDt).request_plan) << "asked once";
  const NavigationStep p = ex.planResult({}, "no plan: the goal is in a wall", w.t);
  EXPECT_EQ(p.outcome, NavigationOutcome::kAborted);
  EXPECT_EQ(p.outcome_text, "no plan: the goal is in a wall");
  EXPECT_FALSE(ex.active());

  ex.startGoal(Pose2(2.0, 0.0, 0.0), w.t);
  const DriveLog run =
      drive(ex, w, 40.0, [](const World&, std::string&) { return straight(0.0, 2.0); });
  EXPECT_EQ(run.outcome, NavigationOutcome::kSucceeded) << run.text;
  EXPECT_EQ(run.plan_requests, 1);
}

TEST(NavigationExecutor, RefusedPathKeepsThePreviousGoalAndBadConfigsThrow) {
  NavigationExecutor ex{NavigationExecutorConfig{}};
  ASSERT_EQ(ex.followPath(straight(0.0, 2.0), Pose2(2.0, 0.0, 0.0), 0.0), "");
  EXPECT_NE(ex.followPath({{0.0, std::nan("")}}, Pose2(1.0, 0.0, 0.0), 0.0), "");
  EXPECT_TRUE(ex.active());
  EXPECT_EQ(ex.goal().x, 2.0);

  NavigationExecutorConfig c;
  c.recovery.backup_speed = 0.5;  // faster than max_reverse_velocity 0.2
  EXPECT_THROW(NavigationExecutor{c}, std::invalid_argument);
  c = NavigationExecutorConfig{};
  c.recovery.wait_time = -1.0;
  EXPECT_NE(c.validate().find("recovery.wait_time"), std::string::npos);
  c = NavigationExecutorConfig{};
  c.pose_timeout = 0.0;
  EXPECT_NE(c.validate().find("pose_timeout"), std::string::npos);
}

}  // namespace
}  // namespace sparse_nav::core::control
