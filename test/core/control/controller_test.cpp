// The two-stage controller core: the polar law (signs, stability conditions, convergence from
// many poses, reverse), Regulated Pure Pursuit, the velocity limiter (property test), stage
// switching with hysteresis, invalid input, and the closed loop on an ideal unicycle.
// Covers core/control/two_stage_controller, pose_regulator, path_follower, velocity_limiter and
// kinematic_rollout.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sparse_nav/core/control/kinematic_rollout.hpp"
#include "sparse_nav/core/control/two_stage_controller.hpp"
#include "sparse_nav/core/control/unicycle.hpp"

namespace sparse_nav::core::control {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------- polar coordinates and law

struct PolarCase {
  const char* name;
  Pose2 robot, goal;
  double rho, alpha, beta;
  bool behind;
};

TEST(PolarCoordinates, TableOfKnownPoses) {
  const double q = M_PI / 4.0;
  const PolarCase cases[] = {
      {"straight behind the goal, facing it", {-1, 0, 0}, {0, 0, 0}, 1.0, 0.0, 0.0, false},
      {"goal to the left", {-1, -1, 0}, {0, 0, 0}, std::sqrt(2.0), q, -q, false},
      {"goal to the right", {-1, 1, 0}, {0, 0, 0}, std::sqrt(2.0), -q, q, false},
      {"goal heading rotated", {0, 0, 0}, {1, 1, M_PI / 2}, std::sqrt(2.0), q, q, false},
      {"goal behind the robot", {1, 0, 0}, {0, 0, 0}, 1.0, M_PI, -M_PI, true},
      {"alpha = -pi/2 is behind", {-1, 0, M_PI / 2}, {0, 0, 0}, 1.0, -M_PI / 2, 0.0, true},
      {"alpha = +pi/2 is ahead", {-1, 0, -M_PI / 2}, {0, 0, 0}, 1.0, M_PI / 2, 0.0, false},
  };
  for (const PolarCase& c : cases) {
    SCOPED_TRACE(c.name);
    const PolarCoordinates p = polarCoordinates(c.robot, c.goal);
    EXPECT_NEAR(p.rho, c.rho, 1e-12);
    EXPECT_NEAR(normalizeAngle(p.alpha - c.alpha), 0.0, 1e-12);
    EXPECT_NEAR(normalizeAngle(p.beta - c.beta), 0.0, 1e-12);
    EXPECT_EQ(goalIsBehind(p), c.behind);
    // At the goal theta = -(alpha + beta): the identity the law's convergence rests on.
    const Pose2 in_goal = Pose2::between(c.goal, c.robot);
    EXPECT_NEAR(normalizeAngle(in_goal.yaw + p.alpha + p.beta), 0.0, 1e-12);
  }
}

TEST(PoseRegulator, TurnsTowardsTheGoalAndDrivesForward) {
  const PolarRegulatorConfig c;
  // Goal ahead-left: turn left (w > 0), drive forward (v > 0).
  VelocityCommand cmd = regulatePose(polarCoordinates({-1, -0.5, 0}, {0, 0, 0}), false, c);
  EXPECT_GT(cmd.v, 0.0);
  EXPECT_GT(cmd.w, 0.0);
  // Mirror: ahead-right -> turn right.
  cmd = regulatePose(polarCoordinates({-1, 0.5, 0}, {0, 0, 0}), false, c);
  EXPECT_LT(cmd.w, 0.0);
  // On the goal's axis, facing it: straight in, no turning.
  cmd = regulatePose(polarCoordinates({-1, 0, 0}, {0, 0, 0}), false, c);
  EXPECT_NEAR(cmd.v, c.k_rho, 1e-12);
  EXPECT_NEAR(cmd.w, 0.0, 1e-12);
  // Reverse: goal straight behind on its axis: back straight in.
  cmd = regulatePose(polarCoordinates({1, 0, 0}, {0, 0, 0}), true, c);
  EXPECT_NEAR(cmd.v, -c.k_rho, 1e-12);
  EXPECT_NEAR(cmd.w, 0.0, 1e-12);
}

/// Integrates a polar law (no limits) from `start`; returns the final pose in the goal frame.
template <typename Law>
Pose2 integrateLaw(const Pose2& start, const Law& law, double seconds) {
  Pose2 pose = start;
  const double dt = 0.002;
  for (double t = 0; t < seconds; t += dt) pose = integrateUnicycle(pose, law(pose), dt);
  return pose;
}

TEST(PoseRegulator, ConvergesPositionAndYawFromManyStartPoses) {
  // The test that catches the classic beta sign bug: with beta's sign flipped the position
  // still converges but the final yaw does not (checked on the buggy law below).
  const PolarRegulatorConfig c;
  const Pose2 goal(0.0, 0.0, 0.0);
  auto law = [&](const Pose2& p) {
    const PolarCoordinates polar = polarCoordinates(p, goal);
    return regulatePose(polar, goalIsBehind(polar), c);
  };
  auto buggy = [&](const Pose2& p) {
    PolarCoordinates polar = polarCoordinates(p, goal);
    polar.beta = normalizeAngle(Pose2::between(goal, p).yaw - polar.alpha);  // wrong sign
    return regulatePose(polar, false, c);
  };
  int starts = 0, buggy_wrong_yaw = 0;
  for (int b = 0; b < 16; ++b) {
    for (int h = 0; h < 16; ++h) {
      const double bearing = 2 * M_PI * b / 16, heading = -M_PI + 2 * M_PI * h / 16 + 0.01;
      const Pose2 start(std::cos(bearing), std::sin(bearing), heading);
      SCOPED_TRACE("start bearing " + std::to_string(bearing) + " heading " +
                   std::to_string(heading));
      const bool behind = goalIsBehind(polarCoordinates(start, goal));
      const Pose2 end = integrateLaw(start, law, 30.0);
      EXPECT_LT(std::hypot(end.x, end.y), 1e-3);
      EXPECT_LT(std::abs(end.yaw), 1e-2);
      ++starts;
      if (!behind) {
        const Pose2 bad = integrateLaw(start, buggy, 30.0);
        if (std::abs(bad.yaw) > 0.1 || std::hypot(bad.x, bad.y) > 0.01) ++buggy_wrong_yaw;
      }
    }
  }
  EXPECT_EQ(starts, 256);
  // The harness can tell: most forward starts end with a wrong yaw under the buggy law.
  EXPECT_GT(buggy_wrong_yaw, 64);
}

TEST(PoseRegulator, ReverseKeepsDrivingBackwardsAndReachesTheGoalYaw) {
  const PolarRegulatorConfig c;
  const Pose2 goal(2.0, 1.0, 0.5);
  for (double dy : {-0.3, 0.0, 0.3}) {
    // The robot stands in front of the goal, facing away from it: the goal is behind.
    const Pose2 start = goal * Pose2(0.5, dy, 0.2);
    ASSERT_TRUE(goalIsBehind(polarCoordinates(start, goal)));
    Pose2 pose = start;
    double max_v = -1.0;
    for (double t = 0; t < 30; t += 0.002) {
      const VelocityCommand cmd = regulatePose(polarCoordinates(pose, goal), true, c);
      max_v = std::max(max_v, cmd.v);
      pose = integrateUnicycle(pose, cmd, 0.002);
    }
    EXPECT_LE(max_v, 1e-9) << "reverse drives backwards only";
    EXPECT_LT(std::hypot(pose.x - goal.x, pose.y - goal.y), 1e-3);
    EXPECT_LT(std::abs(normalizeAngle(pose.yaw - goal.yaw)), 1e-2);
  }
}

TEST(PoseRegulator, ValidateNamesEachStabilityCondition) {
  struct Case {
    double k_rho, k_alpha, k_beta;
    bool strong;
    const char* expected;  // substring, "" = valid
  };
  const Case cases[] = {
      {1.0, 2.7, -0.5, true, ""},
      {3.0, 8.0, -1.5, true, ""},  // Siegwart's example gains
      {0.0, 2.7, -0.5, true, "k_rho > 0"},
      {-1.0, 2.7, -0.5, true, "k_rho > 0"},
      {1.0, 2.7, 0.0, true, "k_beta < 0"},
      {1.0, 2.7, 0.5, true, "k_beta < 0"},
      {1.0, 1.0, -0.5, true, "k_alpha - k_rho > 0"},
      {1.0, 0.5, -0.5, false, "k_alpha - k_rho > 0"},
      {1.0, 1.2, -0.5, true, "strong stability"},
      {1.0, 1.2, -0.5, false, ""},  // weakly stable is accepted when asked for
      {kNan, 2.7, -0.5, true, "finite"},
  };
  for (const Case& k : cases) {
    PolarRegulatorConfig c;
    c.k_rho = k.k_rho;
    c.k_alpha = k.k_alpha;
    c.k_beta = k.k_beta;
    c.require_strong_stability = k.strong;
    const std::string e = c.validate();
    SCOPED_TRACE(std::to_string(k.k_rho) + " " + std::to_string(k.k_alpha) + " " +
                 std::to_string(k.k_beta));
    if (std::string(k.expected).empty()) {
      EXPECT_EQ(e, "");
    } else {
      EXPECT_NE(e.find(k.expected), std::string::npos) << e;
    }
  }
  TwoStageControllerConfig bad;
  bad.regulator.k_beta = 0.2;
  EXPECT_THROW(TwoStageController{bad}, std::invalid_argument);
  EXPECT_NE(bad.validate().find("regulator.k_beta"), std::string::npos);
}

// ------------------------------------------------------------------------- pure pursuit

std::vector<PathPoint> lineAlongX(double length, double clearance = 1e9) {
  std::vector<PathPoint> path;
  for (double x = 0; x <= length + 1e-9; x += 0.05) path.push_back({x, 0.0, clearance});
  return path;
}

TEST(PurePursuit, SteersBackOntoThePathWithPurePursuitCurvature) {
  const PurePursuitConfig c;
  const auto path = lineAlongX(5.0);
  for (double offset : {-0.2, 0.2}) {
    PathProgress progress;
    const PurePursuitResult r = followPath({1.0, offset, 0.0}, 0.0, path, progress, c);
    EXPECT_NEAR((r.carrot - Eigen::Vector2d(1.0, offset)).norm(), r.lookahead, 1e-9);
    EXPECT_NEAR(r.lookahead, c.min_lookahead, 1e-12);  // at rest
    // kappa = 2 y_c / L^2 with y_c = -offset.
    EXPECT_NEAR(r.curvature, 2.0 * -offset / (r.lookahead * r.lookahead), 1e-9);
    EXPECT_EQ(r.command.w > 0.0, offset < 0.0);
    EXPECT_NEAR(r.command.w, r.command.v * r.curvature, 1e-12);
  }
  // Lookahead grows with speed, up to its maximum.
  PathProgress progress;
  EXPECT_NEAR(followPath({1, 0, 0}, 0.4, path, progress, c).lookahead, 0.6, 1e-12);
  EXPECT_NEAR(followPath({1, 0, 0}, 5.0, path, progress, c).lookahead, c.max_lookahead, 1e-12);
}

/// Closest approach of the robot to the end of a wall at the origin, driving a hairpin path
/// round it at the planner's 0.35 m clearance (as round a thin wall's end in the maze).
double closestApproachRoundAWallEnd(const TwoStageControllerConfig& config) {
  std::vector<PathPoint> path;
  for (double x = -2.0; x < 0.0; x += 0.05) path.push_back({x, 0.35});
  for (int k = 0; k <= 30; ++k) {
    const double a = M_PI / 2 - M_PI * k / 30.0;
    path.push_back({0.35 * std::cos(a), 0.35 * std::sin(a)});
  }
  for (double x = -0.05; x >= -2.0; x -= 0.05) path.push_back({x, -0.35});
  TwoStageController controller(config);
  const Pose2 goal(-2.0, -0.35, M_PI);
  controller.reset(path, goal);
  Pose2 pose(-2.0, 0.35, 0.0);
  VelocityCommand command;
  double closest = std::numeric_limits<double>::infinity();
  for (int step = 0; step < 1200; ++step) {
    const ControllerOutput out = controller.compute(pose, command, 0.05);
    command = out.command;
    for (int sub = 0; sub < 5; ++sub) {
      pose = integrateUnicycle(pose, command, 0.01);
      closest = std::min(closest, std::hypot(pose.x, pose.y));
    }
    if (out.status == ControllerStatus::kSucceeded) break;
  }
  return closest;
}

TEST(PurePursuit, ShortLookaheadRoundAHairpinKeepsClearOfTheWallsEnd) {
  TwoStageControllerConfig config;
  const double with_rule = closestApproachRoundAWallEnd(config);
  config.follower.max_chord_deviation = 0.0;  // the paper's lookahead alone
  const double without = closestApproachRoundAWallEnd(config);
  // The chord of a 0.6 m lookahead cuts a 0.35 m bend by up to 0.17 m; a 0.2 m robot touches.
  EXPECT_GT(with_rule, 0.29) << "without the rule: " << without;
  EXPECT_LT(without, with_rule - 0.05);
}

TEST(PurePursuit, RegulatesSpeedByCurvatureClearanceAndApproach) {
  const PurePursuitConfig c;
  PathProgress progress;
  // Straight, open, far from the end: full speed.
  EXPECT_NEAR(followPath({1, 0, 0}, 0, lineAlongX(5), progress, c).command.v,
              c.desired_linear_velocity, 1e-12);
  // Tight curvature (offset from the path): slower.
  progress = {};
  const PurePursuitResult curved = followPath({1, -0.2, 0}, 0, lineAlongX(5), progress, c);
  EXPECT_LT(curved.command.v, c.desired_linear_velocity);
  EXPECT_NEAR(curved.command.v,
              std::max(c.min_regulated_velocity, c.desired_linear_velocity *
                                                     (1.0 / std::abs(curved.curvature)) /
                                                     c.regulated_min_radius),
              1e-9);
  // Low clearance on the path ahead: v_max * clearance / clearance_distance.
  progress = {};
  const PurePursuitResult narrow = followPath({1, 0, 0}, 0, lineAlongX(5, 0.3), progress, c);
  EXPECT_NEAR(narrow.clearance, 0.3, 1e-12);
  EXPECT_NEAR(narrow.command.v, c.desired_linear_velocity * 0.3 / c.clearance_distance, 1e-9);
  // The clearance callback counts too, and never below min_regulated_velocity.
  progress = {};
  const PurePursuitResult tight = followPath({1, 0, 0}, 0, lineAlongX(5), progress, c,
                                             [](const Eigen::Vector2d&) { return 0.01; });
  EXPECT_NEAR(tight.command.v, c.min_regulated_velocity, 1e-12);
  // Near the end: approach slow-down (the first call projects onto the whole path).
  progress = {};
  const PurePursuitResult end = followPath({4.7, 0, 0}, 0, lineAlongX(5), progress, c);
  EXPECT_NEAR(end.remaining_length, 0.3, 1e-9);
  EXPECT_NEAR(end.command.v, c.desired_linear_velocity * 0.3 / c.approach_distance, 1e-9);
}

TEST(PurePursuit, RotatesInPlaceWhenFacingAwayWithHysteresis) {
  const PurePursuitConfig c;
  const auto path = lineAlongX(5);
  PathProgress progress;
  PurePursuitResult r = followPath({1, 0, M_PI - 0.1}, 0, path, progress, c);
  EXPECT_TRUE(r.rotating_to_heading);
  EXPECT_EQ(r.command.v, 0.0);
  EXPECT_LT(r.command.w, 0.0);  // shortest way round: clockwise from +170 deg
  // Between half the angle and the angle: still rotating (entered above the threshold).
  r = followPath({1, 0, 0.6 * c.rotate_to_heading_angle}, 0, path, progress, c);
  EXPECT_TRUE(r.rotating_to_heading);
  r = followPath({1, 0, 0.4 * c.rotate_to_heading_angle}, 0, path, progress, c);
  EXPECT_FALSE(r.rotating_to_heading);
  EXPECT_GT(r.command.v, 0.0);
  r = followPath({1, 0, 0.6 * c.rotate_to_heading_angle}, 0, path, progress, c);
  EXPECT_FALSE(r.rotating_to_heading);  // and not re-entered below the threshold
}

TEST(PurePursuit, ProgressOnlyMovesForward) {
  // A U-shaped path whose return leg passes 0.4 m from its start: a robot at the start must
  // not jump to the return leg.
  std::vector<PathPoint> path;
  for (double x = 0; x <= 3.0; x += 0.05) path.push_back({x, 0.0});
  for (double x = 3.0; x >= 0.0; x -= 0.05) path.push_back({x, 0.4});
  const PurePursuitConfig c;  // progress_search_distance 2 m
  PathProgress progress;
  followPath({0.0, 0.0, 0.0}, 0, path, progress, c);  // the robot starts where the path does
  const PurePursuitResult r = followPath({0.5, 0.25, 0.0}, 0, path, progress, c);
  EXPECT_LT(progress.segment, 20u);
  EXPECT_GT(r.remaining_length, 5.0);
}

// ---------------------------------------------------------------------------- limiter

TEST(VelocityLimiter, PropertyNeverExceedsAnyLimit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> big(-5.0, 5.0), unit(0.0, 1.0);
  const VelocityLimits l;
  VelocityCommand prev;
  for (int i = 0; i < 200000; ++i) {
    VelocityCommand desired{big(rng), big(rng)};
    if (i % 97 == 0) desired.v = kNan;
    if (i % 89 == 0) desired.w = std::numeric_limits<double>::infinity();
    const double dt = 0.2 * unit(rng) + 1e-4;
    const VelocityCommand c = limitVelocity(desired, prev, dt, l);
    ASSERT_TRUE(c.isFinite());
    ASSERT_LE(c.v, l.max_linear_velocity);
    ASSERT_GE(c.v, -l.max_reverse_velocity);
    ASSERT_LE(std::abs(c.w), l.max_angular_velocity);
    ASSERT_LE(std::abs(c.v - prev.v), l.max_linear_acceleration * dt * (1 + 1e-12));
    ASSERT_LE(std::abs(c.w - prev.w), l.max_angular_acceleration * dt * (1 + 1e-12));
    prev = c;
  }
}

TEST(VelocityLimiter, VelocityScalingKeepsCurvature) {
  const VelocityLimits l;
  const VelocityCommand c = scaleToVelocityLimits({2.0, 1.0}, l);  // v bound binds
  EXPECT_DOUBLE_EQ(c.v, l.max_linear_velocity);
  EXPECT_NEAR(c.w / c.v, 0.5, 1e-12);
  const VelocityCommand d = scaleToVelocityLimits({0.3, 6.0}, l);  // w bound binds
  EXPECT_DOUBLE_EQ(d.w, l.max_angular_velocity);
  EXPECT_NEAR(d.w / d.v, 20.0, 1e-12);
  const VelocityCommand r = scaleToVelocityLimits({-1.0, 0.5}, l);  // reverse bound
  EXPECT_DOUBLE_EQ(r.v, -l.max_reverse_velocity);
  EXPECT_NEAR(r.w / r.v, -0.5, 1e-12);
}

TEST(VelocityLimiter, ValidateNamesTheField) {
  VelocityLimits l;
  l.max_angular_acceleration = 0.0;
  EXPECT_NE(l.validate().find("max_angular_acceleration"), std::string::npos);
  l = {};
  l.max_reverse_velocity = -1.0;
  EXPECT_NE(l.validate().find("max_reverse_velocity"), std::string::npos);
}

// ------------------------------------------------------------------ the two-stage controller

TEST(TwoStageController, ConfigValidateNamesFields) {
  struct Case {
    void (*mutate)(TwoStageControllerConfig&);
    const char* field;
  };
  const Case cases[] = {
      {[](TwoStageControllerConfig& c) { c.switch_out_distance = c.switch_in_distance; },
       "switch_out_distance"},
      {[](TwoStageControllerConfig& c) { c.switch_in_distance = -1; }, "switch_in_distance"},
      {[](TwoStageControllerConfig& c) { c.xy_tolerance = 0; }, "xy_tolerance"},
      {[](TwoStageControllerConfig& c) { c.yaw_tolerance = kNan; }, "yaw_tolerance"},
      {[](TwoStageControllerConfig& c) { c.follower.min_lookahead = 0; }, "follower.min_lookahead"},
      {[](TwoStageControllerConfig& c) { c.limits.max_linear_velocity = 0; },
       "limits.max_linear_velocity"},
      {[](TwoStageControllerConfig& c) { c.regulator.k_rho = 0; }, "regulator.k_rho"},
  };
  EXPECT_EQ(TwoStageControllerConfig{}.validate(), "");
  for (const Case& k : cases) {
    TwoStageControllerConfig c;
    k.mutate(c);
    EXPECT_NE(c.validate().find(k.field), std::string::npos) << k.field << ": " << c.validate();
  }
}

TEST(TwoStageController, SwitchesStagesWithHysteresis) {
  const TwoStageControllerConfig cfg;  // d_in 0.5, d_out 0.8
  TwoStageController c(cfg);
  const Pose2 goal(5.0, 0.0, 0.0);
  ASSERT_EQ(c.reset(lineAlongX(5.0), goal), "");
  struct Step {
    double x;
    ControllerPhase expected;
  };
  // Robot placed along the path (facing the goal) at these x; distance = 5 - x.
  const Step steps[] = {
      {3.0, ControllerPhase::kFollowPath},    {4.45, ControllerPhase::kFollowPath},
      {4.55, ControllerPhase::kRegulatePose},  // 0.45 < d_in
      {4.3, ControllerPhase::kRegulatePose},   // 0.7: between d_in and d_out, stays
      {4.15, ControllerPhase::kFollowPath},    // 0.85 > d_out
      {4.3, ControllerPhase::kFollowPath},     // 0.7 again: stays in stage 1
      {4.6, ControllerPhase::kRegulatePose},
  };
  for (const Step& s : steps) {
    const ControllerOutput out = c.compute({s.x, 0.0, 0.0}, c.lastCommand(), 0.05);
    EXPECT_EQ(out.phase, s.expected) << "x = " << s.x << " got " << toString(out.phase);
    EXPECT_EQ(out.status, ControllerStatus::kActive);
  }
}

TEST(TwoStageController, DoesNotSwitchWhereThePathPassesNearItsGoalEarly) {
  // The path goes 3 m right, 0.6 m up and back: its start is 0.6 m from the goal's ... the
  // robot at the start is 0.3 m from the goal in a straight line but 6 m along the path.
  std::vector<PathPoint> path;
  for (double x = 0; x <= 3.0; x += 0.05) path.push_back({x, 0.0});
  for (double x = 3.0; x >= 0.0; x -= 0.05) path.push_back({x, 0.6});
  const Pose2 goal(0.0, 0.6, M_PI);
  TwoStageController c(TwoStageControllerConfig{});
  ASSERT_EQ(c.reset(path, goal), "");
  const ControllerOutput out = c.compute({0.0, 0.3, 0.0}, {}, 0.05);
  EXPECT_EQ(out.phase, ControllerPhase::kFollowPath);
}

TEST(TwoStageController, InvalidInputStopsWithinLimitsAndSaysWhy) {
  const TwoStageControllerConfig cfg;
  TwoStageController c(cfg);
  ASSERT_EQ(c.reset(lineAlongX(5.0), {5, 0, 0}), "");
  // From rest: exactly zero at once.
  ControllerOutput out = c.compute({kNan, 0, 0}, {}, 0.05);
  EXPECT_EQ(out.status, ControllerStatus::kInvalidInput);
  EXPECT_NE(out.reason.find("pose"), std::string::npos);
  EXPECT_EQ(out.command.v, 0.0);
  EXPECT_EQ(out.command.w, 0.0);
  // Get moving, then NaN velocity: a ramped stop at the deceleration limit, then zero.
  for (int i = 0; i < 40; ++i) out = c.compute({1.0 + 0.01 * i, 0, 0}, c.lastCommand(), 0.05);
  ASSERT_GT(out.command.v, 0.3);
  double v = out.command.v;
  int cycles = 0;
  while (v > 0.0 && cycles < 100) {
    out = c.compute({1.5, 0, 0}, {kNan, 0}, 0.05);
    EXPECT_EQ(out.status, ControllerStatus::kInvalidInput);
    EXPECT_NE(out.reason.find("velocity"), std::string::npos);
    EXPECT_LE(v - out.command.v, cfg.limits.max_linear_acceleration * 0.05 * (1 + 1e-12));
    EXPECT_LT(out.command.v, v);
    v = out.command.v;
    ++cycles;
  }
  EXPECT_EQ(v, 0.0);
  EXPECT_LE(cycles, 15);
  // Valid input again: the goal is resumed.
  out = c.compute({1.5, 0, 0}, {}, 0.05);
  EXPECT_EQ(out.status, ControllerStatus::kActive);
  // A NaN dt uses the nominal period.
  out = c.compute({1.5, 0, 0}, c.lastCommand(), kNan);
  EXPECT_TRUE(out.command.isFinite());
  // Bad goals are refused.
  EXPECT_NE(c.reset(lineAlongX(1.0), {kNan, 0, 0}), "");
  EXPECT_EQ(c.phase(), ControllerPhase::kIdle);
  std::vector<PathPoint> bad = lineAlongX(1.0);
  bad[3].clearance = -1.0;
  EXPECT_NE(c.reset(bad, {1, 0, 0}).find("path point 3"), std::string::npos);
}

TEST(TwoStageController, ANewGoalRampsFromTheMeasuredVelocity) {
  const TwoStageControllerConfig cfg;
  TwoStageController c(cfg);
  ASSERT_EQ(c.reset(lineAlongX(5.0), {5, 0, 0}), "");
  // Moving at 0.4 m/s (someone else drove), a new goal behind: no jump to zero or reverse.
  ASSERT_EQ(c.reset({}, {-3, 0, 0}), "");
  const ControllerOutput out = c.compute({0, 0, 0}, {0.4, 0.0}, 0.05);
  EXPECT_NEAR(out.command.v, 0.4 - cfg.limits.max_linear_acceleration * 0.05, 1e-12);
  // A measured velocity beyond the bounds starts from the bound.
  ASSERT_EQ(c.reset({}, {3, 0, 0}), "");
  EXPECT_LE(c.compute({0, 0, 0}, {2.0, 0.0}, 0.05).command.v, cfg.limits.max_linear_velocity);
}

TEST(TwoStageController, PropertyLimitsHoldOverRandomSequences) {
  // Random goals, paths, poses jumping around (including NaN), random dt: the command sequence
  // never breaks a velocity or acceleration limit.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), ang(-M_PI, M_PI), unit(0.0, 1.0);
  const TwoStageControllerConfig cfg;
  const VelocityLimits& l = cfg.limits;
  TwoStageController c(cfg);
  VelocityCommand prev;
  for (int episode = 0; episode < 300; ++episode) {
    const Pose2 goal(pos(rng), pos(rng), ang(rng));
    const Pose2 from(pos(rng), pos(rng), 0);
    c.reset(episode % 5 == 0 ? std::vector<PathPoint>{} : straightPath(from, goal), goal);
    Pose2 pose(pos(rng), pos(rng), ang(rng));
    for (int i = 0; i < 100; ++i) {
      const double dt = 0.1 * unit(rng) + 0.005;
      Pose2 input = pose;
      if (unit(rng) < 0.03) input.x = kNan;
      if (unit(rng) < 0.05) pose = Pose2(pos(rng), pos(rng), ang(rng));  // teleport
      const ControllerOutput out = c.compute(input, prev, dt);
      const VelocityCommand& cmd = out.command;
      ASSERT_TRUE(cmd.isFinite());
      ASSERT_LE(cmd.v, l.max_linear_velocity);
      ASSERT_GE(cmd.v, -l.max_reverse_velocity);
      ASSERT_LE(std::abs(cmd.w), l.max_angular_velocity);
      ASSERT_LE(std::abs(cmd.v - prev.v), l.max_linear_acceleration * dt * (1 + 1e-12));
      ASSERT_LE(std::abs(cmd.w - prev.w), l.max_angular_acceleration * dt * (1 + 1e-12));
      pose = integrateUnicycle(pose, cmd, dt);
      prev = cmd;
    }
  }
}

TEST(TwoStageController, ReportsSuccessOnlyStoppedInsideTolerances) {
  const TwoStageControllerConfig cfg;
  const Pose2 start(0.0, 0.0, 0.0), goal(2.0, 1.0, -1.0);
  TwoStageController c(cfg);
  ASSERT_EQ(c.reset(straightPath(start, goal), goal), "");
  Pose2 pose = start;
  VelocityCommand prev;
  bool succeeded = false;
  for (int i = 0; i < 2000 && !succeeded; ++i) {
    const ControllerOutput out = c.compute(pose, prev, 0.05);
    if (out.status == ControllerStatus::kSucceeded) {
      succeeded = true;
      EXPECT_EQ(out.command.v, 0.0);
      EXPECT_EQ(out.command.w, 0.0);
      EXPECT_LE(out.distance_to_goal, cfg.xy_tolerance);
      EXPECT_LE(std::abs(out.yaw_error), cfg.yaw_tolerance);
    }
    pose = integrateUnicycle(pose, out.command, 0.05);
    prev = out.command;
  }
  EXPECT_TRUE(succeeded);
  // Stays succeeded with a zero command.
  const ControllerOutput again = c.compute(pose, {}, 0.05);
  EXPECT_EQ(again.status, ControllerStatus::kSucceeded);
  EXPECT_EQ(again.command.v, 0.0);
}

// The gtest twin of bench/controller_kinematic.cpp (same grid, no timing).
TEST(TwoStageController, KinematicGridEveryStartReachesTheGoalWithinLimits) {
  const TwoStageControllerConfig cfg;
  const VelocityLimits& l = cfg.limits;
  const double period = 0.05;
  int runs = 0, reached = 0, reverse = 0;
  for (const Pose2& goal : {Pose2(0, 0, 0), Pose2(3, -2, 2.2)}) {
    for (double radius : {0.05, 0.2, 0.4, 0.7, 1.0, 2.0, 4.0}) {
      for (int b = 0; b < 12; ++b) {
        for (int h = 0; h < 12; ++h) {
          const double bearing = 2 * M_PI * b / 12;
          const Pose2 start(goal.x + radius * std::cos(bearing),
                            goal.y + radius * std::sin(bearing), -M_PI + 2 * M_PI * h / 12);
          const RolloutResult r =
              rolloutKinematic(cfg, start, goal, straightPath(start, goal), period, 120.0);
          ++runs;
          if (r.used_reverse) ++reverse;
          EXPECT_TRUE(r.reached) << "start " << start.x << " " << start.y << " " << start.yaw
                                 << ": xy " << r.final_xy_error << " yaw " << r.final_yaw_error;
          if (r.reached) ++reached;
          // No overshoot at the stop: the final yaw stays inside the rotate-in-place target
          // (a hand-over from the polar law while turning fast used to overshoot it).
          EXPECT_LE(std::abs(r.final_yaw_error),
                    cfg.yaw_reached_fraction * cfg.yaw_tolerance + 1e-3);
          EXPECT_LE(r.max_forward_v, l.max_linear_velocity);
          EXPECT_LE(r.max_reverse_v, l.max_reverse_velocity);
          EXPECT_LE(r.max_abs_w, l.max_angular_velocity);
          EXPECT_LE(r.max_abs_linear_acceleration, l.max_linear_acceleration * (1 + 1e-9));
          EXPECT_LE(r.max_abs_angular_acceleration, l.max_angular_acceleration * (1 + 1e-9));
        }
      }
    }
  }
  EXPECT_EQ(reached, runs);
  EXPECT_GT(reverse, 0);  // the reverse branch is exercised
}

}  // namespace
}  // namespace sparse_nav::core::control
