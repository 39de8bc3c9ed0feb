// The simulator core: ray casting against a known room, no tunnelling through thin walls (rays
// and robot), collisions counted, the base's limits, laser noise and no-return reporting,
// odometry drift statistics against the motion model, determinism.
// Covers core/sim/occupancy_world, diff_drive_base, laser_simulator, odometry_noise and door.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/door.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"

namespace sparse_nav::core::sim {
namespace {

constexpr double kRes = 0.05;

/// An empty grid covering [x0, x1] x [y0, y1].
OccupancyWorld emptyWorld(double x0, double y0, double x1, double y1) {
  OccupancyWorld w;
  w.resolution = kRes;
  w.origin_x = x0;
  w.origin_y = y0;
  w.width = static_cast<int>(std::round((x1 - x0) / kRes));
  w.height = static_cast<int>(std::round((y1 - y0) / kRes));
  w.occupied.assign(static_cast<std::size_t>(w.width * w.height), 0);
  return w;
}

/// Marks every cell whose centre lies in the box.
void addBox(OccupancyWorld& w, double x0, double y0, double x1, double y1) {
  for (int cy = 0; cy < w.height; ++cy)
    for (int cx = 0; cx < w.width; ++cx) {
      const double x = w.origin_x + (cx + 0.5) * kRes, y = w.origin_y + (cy + 0.5) * kRes;
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) w.occupied[cy * w.width + cx] = 1;
    }
}

/// A room with free interior [0, 4] x [0, 3] and one-cell walls around it.
OccupancyWorld room() {
  OccupancyWorld w = emptyWorld(-0.25, -0.25, 4.25, 3.25);
  addBox(w, -0.05, -0.05, 0.0, 3.05);
  addBox(w, 4.0, -0.05, 4.05, 3.05);
  addBox(w, -0.05, -0.05, 4.05, 0.0);
  addBox(w, -0.05, 3.0, 4.05, 3.05);
  return w;
}

double roomDistance(double x, double y, double angle) {
  const double dx = std::cos(angle), dy = std::sin(angle);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (4.0 - x) / dx);
  if (dx < -1e-12) t = std::min(t, (0.0 - x) / dx);
  if (dy > 1e-12) t = std::min(t, (3.0 - y) / dy);
  if (dy < -1e-12) t = std::min(t, (0.0 - y) / dy);
  return t;
}

TEST(OccupancyWorld, RayCastAgainstAKnownRoom) {
  const OccupancyWorld w = room();
  ASSERT_EQ(w.validate(), "");
  EXPECT_NEAR(w.castRay(1.0, 1.0, 0.0, 10.0), 3.0, 1e-9);
  EXPECT_NEAR(w.castRay(1.0, 1.0, M_PI / 2, 10.0), 2.0, 1e-9);
  EXPECT_NEAR(w.castRay(1.0, 1.0, M_PI, 10.0), 1.0, 1e-9);
  EXPECT_NEAR(w.castRay(1.0, 1.0, -M_PI / 2, 10.0), 1.0, 1e-9);
  EXPECT_NEAR(w.castRay(1.0, 1.0, M_PI / 4, 10.0), 2.0 * std::sqrt(2.0), 1e-9);
  for (int i = 0; i < 720; ++i) {
    const double a = -M_PI + 2 * M_PI * i / 720.0;
    for (const auto& [x, y] : {std::pair{1.0, 1.0}, std::pair{3.33, 0.41}, std::pair{0.2, 2.9}})
      ASSERT_NEAR(w.castRay(x, y, a, 10.0), roomDistance(x, y, a), 1e-9)
          << x << " " << y << " " << a;
  }
  // Beyond max range: no return; starting inside a wall: 0.
  EXPECT_TRUE(std::isinf(w.castRay(1.0, 1.0, 0.0, 2.5)));
  EXPECT_EQ(w.castRay(-0.03, 1.0, 0.0, 10.0), 0.0);
}

TEST(OccupancyWorld, TheGridsBorderIsAWallForTheLaserAsForCollisions) {
  // Free space up to the image's edge (as the maze's outer corridor): the ray stops there, and
  // a start outside the grid is inside an obstacle.
  const OccupancyWorld w = emptyWorld(0.0, 0.0, 4.0, 3.0);
  EXPECT_NEAR(w.castRay(1.0, 1.0, 0.0, 10.0), 3.0, 1e-9);
  EXPECT_NEAR(w.castRay(1.0, 1.0, M_PI, 10.0), 1.0, 1e-9);
  EXPECT_NEAR(w.castRay(1.0, 1.0, M_PI / 2, 10.0), 2.0, 1e-9);
  EXPECT_TRUE(std::isinf(w.castRay(1.0, 1.0, 0.0, 2.5)));  // beyond range: still no return
  EXPECT_EQ(w.castRay(-1.0, 1.0, 0.0, 10.0), 0.0);
  EXPECT_TRUE(w.discCollides(3.9, 1.0, 0.2));
  EXPECT_FALSE(w.discCollides(3.7, 1.0, 0.2));
}

TEST(OccupancyWorld, AnAddedDiscIsSeenAndHitAndCannotBePlacedOnTheRobot) {
  auto world = std::make_shared<OccupancyWorld>(room());
  DiffDriveBase base(DiffDriveConfig{}, world, Pose2(1.0, 1.5, 0.0));
  auto boxed = std::make_shared<OccupancyWorld>(*world);
  boxed->addDisc(2.5, 1.5, 0.15);
  EXPECT_TRUE(boxed->occupiedAt(2.5, 1.5));
  EXPECT_TRUE(boxed->occupiedAt(2.62, 1.5));
  EXPECT_FALSE(boxed->occupiedAt(2.72, 1.5));
  // The ray from the robot now stops at the disc's near edge (within a cell), not the wall.
  EXPECT_NEAR(boxed->castRay(1.0, 1.5, 0.0, 10.0), 1.35, kRes);
  EXPECT_TRUE(base.replaceWorld(boxed));
  for (int i = 0; i < 400; ++i) base.step({0.5, 0.0}, 0.01);  // drive into it
  EXPECT_GE(base.collisions(), 1u);
  EXPECT_LT(base.pose().x, 2.5 - 0.15 - 0.2 + 1e-9);
  // A disc on the robot is refused, and the world kept.
  auto on_robot = std::make_shared<OccupancyWorld>(*boxed);
  on_robot->addDisc(base.pose().x, base.pose().y, 0.05);
  EXPECT_FALSE(base.replaceWorld(on_robot));
  EXPECT_FALSE(base.world().occupiedAt(base.pose().x, base.pose().y));
  EXPECT_FALSE(base.replaceWorld(nullptr));
}

TEST(OccupancyWorld, RaysAndTheRobotDoNotTunnelThroughOneCellWalls) {
  // A one-cell wall at x in [2.0, 2.05) across the whole world, and a one-cell diagonal wall.
  OccupancyWorld w = emptyWorld(0.0, 0.0, 4.0, 4.0);
  addBox(w, 2.0, 0.0, 2.05, 4.0);
  for (int i = 0; i < 80; ++i) w.occupied[static_cast<std::size_t>(i * w.width + i)] = 1;
  for (int i = 0; i < 3600; ++i) {
    const double a = -M_PI / 2 + 0.999 * M_PI * i / 3600.0;  // rays heading right
    const double r = w.castRay(1.0, 2.1, a, 100.0);
    // Steeper rays reach the grid's border, which is a wall too, at the top or bottom.
    ASSERT_TRUE(std::isfinite(r)) << a;
    ASSERT_LE(1.0 + r * std::cos(a), 2.0 + 1e-9) << a;
    // The diagonal: from above it (x < y) rays heading down-right must stop at it.
    if (a >= 0.0) continue;
    const double r2 = w.castRay(0.5, 1.5, a, 100.0);
    const double hx = 0.5 + r2 * std::cos(a), hy = 1.5 + r2 * std::sin(a);
    ASSERT_LE(hx - hy, kRes + 1e-9) << a;  // never beyond the diagonal's band
  }
  // A tiny, fast robot with huge time steps stops in front of the wall.
  DiffDriveConfig config;
  config.robot_radius = 0.02;
  config.limits.max_linear_acceleration = 100.0;
  DiffDriveBase base(config, std::make_shared<OccupancyWorld>(w), Pose2(1.0, 2.1, 0.0));
  for (int i = 0; i < 20; ++i) base.step({1.0, 0.0}, 0.5);
  EXPECT_LE(base.pose().x, 2.0 - 0.02);
  EXPECT_GT(base.pose().x, 2.0 - 0.02 - 0.25 * kRes - 1e-9);  // stopped within a sub-step
  EXPECT_EQ(base.collisions(), 1u);
}

TEST(DiffDriveBase, CountsCollisionsAndNeverOverlapsAWall) {
  const auto w = std::make_shared<OccupancyWorld>(room());
  DiffDriveConfig config;  // radius 0.2
  DiffDriveBase base(config, w, Pose2(2.0, 1.5, 0.0));
  auto drive = [&](double v, double seconds) {
    for (double t = 0; t < seconds; t += 0.01) {
      base.step({v, 0.0}, 0.01);
      ASSERT_FALSE(w->discCollides(base.pose().x, base.pose().y, config.robot_radius));
    }
  };
  drive(0.8, 4.0);  // into the east wall
  EXPECT_EQ(base.collisions(), 1u);
  EXPECT_GT(base.blockedSteps(), 10u);  // kept pushing: blocked steps, one collision
  EXPECT_TRUE(base.inContact());
  EXPECT_LT(base.pose().x, 4.0 - 0.2);
  EXPECT_GT(base.pose().x, 4.0 - 0.2 - 0.02);
  drive(-0.3, 1.0);  // back off
  EXPECT_FALSE(base.inContact());
  drive(0.5, 2.0);  // and again
  EXPECT_EQ(base.collisions(), 2u);
  // Turning in place at the wall is allowed (a disc does not sweep).
  const double yaw = base.pose().yaw;
  for (int i = 0; i < 50; ++i) base.step({0.0, 1.0}, 0.01);
  EXPECT_GT(std::abs(normalizeAngle(base.pose().yaw - yaw)), 0.1);
  // A start in a wall is refused.
  EXPECT_THROW(DiffDriveBase(config, w, Pose2(0.1, 1.0, 0.0)), std::invalid_argument);
}

TEST(DiffDriveBase, ExecutesCommandsThroughItsLimits) {
  DiffDriveConfig config;
  DiffDriveBase base(config, std::make_shared<OccupancyWorld>(room()), Pose2(1.0, 1.5, 0.0));
  base.step({5.0, 0.0}, 0.1);
  EXPECT_NEAR(base.velocity().v, config.limits.max_linear_acceleration * 0.1, 1e-12);
  for (int i = 0; i < 30; ++i) base.step({5.0, 0.0}, 0.1);
  EXPECT_LE(base.velocity().v, config.limits.max_linear_velocity);
  base.step({std::numeric_limits<double>::quiet_NaN(), 0.0}, 0.1);  // NaN: ramp to zero
  EXPECT_TRUE(base.velocity().isFinite());
}

TEST(LaserSimulator, NoiseFreeScanMatchesTheRoomAndBeamGeometry) {
  LaserSimConfig c;
  c.noise_sigma = 0.0;
  c.mounting = Pose2(0.1, 0.05, 0.2);
  LaserSimulator laser(c, 1);
  const OccupancyWorld w = room();
  const Pose2 base(1.5, 1.2, 0.7);
  const LaserScan s = laser.scan(w, base, 12.5);
  ASSERT_EQ(s.ranges.size(), 360u);
  EXPECT_NEAR(s.angle_increment * 360, 2 * M_PI, 1e-12);
  EXPECT_NEAR(s.angle_min, -M_PI, 1e-12);
  EXPECT_EQ(s.stamp, 12.5);
  const Pose2 l = base * c.mounting;
  for (int i = 0; i < 360; ++i)
    ASSERT_NEAR(s.ranges[i], roomDistance(l.x, l.y, l.yaw + s.angle_min + i * s.angle_increment),
                1e-5);
  // A partial field of view spans it exactly.
  c.field_of_view = M_PI;
  c.beams = 181;
  EXPECT_NEAR(c.angleMin() + 180 * c.angleIncrement(), M_PI / 2, 1e-12);
}

TEST(LaserSimulator, NoiseStatisticsAndNoReturnReporting) {
  LaserSimConfig c;
  c.noise_sigma = 0.02;
  c.mounting = Pose2();
  LaserSimulator laser(c, 3);
  const OccupancyWorld w = room();
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int k = 0; k < 50; ++k) {
    const LaserScan s = laser.scan(w, Pose2(2.0, 1.5, 0.0), 0.0);
    for (int i = 0; i < 360; ++i) {
      const double e = s.ranges[i] - roomDistance(2.0, 1.5, s.angle_min + i * s.angle_increment);
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, 0.0, 4 * 0.02 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.001);
  // range_max below the room: every beam is a no-return, reported as configured.
  c.range_max = 0.5;
  for (NoReturnReport mode : {NoReturnReport::kRangeMax, NoReturnReport::kInfinity}) {
    c.no_return = mode;
    LaserSimulator short_laser(c, 3);
    const LaserScan s = short_laser.scan(w, Pose2(2.0, 1.5, 0.0), 0.0);
    for (float r : s.ranges) {
      if (mode == NoReturnReport::kRangeMax) {
        ASSERT_EQ(r, 0.5f);
      } else {
        ASSERT_TRUE(std::isinf(r));
      }
    }
  }
  c.beams = 1;
  EXPECT_NE(c.validate().find("beams"), std::string::npos);
}

TEST(OdometryNoise, DriftStatisticsFollowTheMotionModel) {
  // 1 m straight in 20 increments of 5 cm: rot1 = rot2 = 0, so per increment
  // var(trans) = alpha3 d^2, var(rot1) = var(rot2) = alpha2 d^2. The heading error after the
  // drive has variance 2 N alpha2 d^2 and the along-track error N alpha3 d^2.
  OdometryNoiseConfig c;
  OdometryNoise noise(c, 42);
  const int runs = 4000, steps = 20;
  const double d = 0.05;
  double sx = 0, sx2 = 0, syaw = 0, syaw2 = 0;
  for (int r = 0; r < runs; ++r) {
    Pose2 odom;
    for (int i = 0; i < steps; ++i) odom = noise.apply(odom, Pose2(d, 0.0, 0.0));
    const double ex = odom.x - 1.0, eyaw = odom.yaw;
    sx += ex;
    sx2 += ex * ex;
    syaw += eyaw;
    syaw2 += eyaw * eyaw;
  }
  const double var_x = steps * c.alpha3 * d * d, var_yaw = 2 * steps * c.alpha2 * d * d;
  EXPECT_NEAR(sx / runs, 0.0, 4 * std::sqrt(var_x / runs));
  EXPECT_NEAR(syaw / runs, 0.0, 4 * std::sqrt(var_yaw / runs));
  EXPECT_NEAR(sx2 / runs / var_x, 1.0, 0.1);
  EXPECT_NEAR(syaw2 / runs / var_yaw, 1.0, 0.1);
  // Pure rotation: var(rot) from alpha1, and translation noise from alpha4.
  OdometryNoise turn(c, 43);
  double sr2 = 0;
  for (int r = 0; r < runs; ++r) {
    const Pose2 o = turn.apply(Pose2(), Pose2(0.0, 0.0, 0.5));
    sr2 += (o.yaw - 0.5) * (o.yaw - 0.5);
  }
  // rot1 = 0, rot2 = 0.5: var(yaw) = alpha1 * 0.25.
  EXPECT_NEAR(sr2 / runs / (c.alpha1 * 0.25), 1.0, 0.1);
  // Backward motion is not a half turn of rotation noise.
  OdometryNoise back(c, 44);
  const Pose2 b = back.apply(Pose2(), Pose2(-0.05, 0.0, 0.0));
  EXPECT_NEAR(b.x, -0.05, 0.01);
  EXPECT_NEAR(normalizeAngle(b.yaw), 0.0, 0.01);
  c.alpha3 = -1;
  EXPECT_NE(c.validate().find("alpha3"), std::string::npos);
}

TEST(Simulator, SeededRunsAreIdentical) {
  auto run = [] {
    LaserSimulator laser(LaserSimConfig{}, 9);
    OdometryNoise odom(OdometryNoiseConfig{}, 9);
    Pose2 o;
    std::vector<float> all;
    for (int i = 0; i < 5; ++i) {
      const LaserScan s = laser.scan(room(), Pose2(1.0 + 0.1 * i, 1.0, 0.0), 0.0);
      all.insert(all.end(), s.ranges.begin(), s.ranges.end());
      o = odom.apply(o, Pose2(0.1, 0.0, 0.01));
    }
    all.push_back(static_cast<float>(o.x));
    all.push_back(static_cast<float>(o.yaw));
    return all;
  };
  EXPECT_EQ(run(), run());
}

TEST(Door, OpensAndClosesOnItsScheduleAndBlocksWhenClosed) {
  std::string error;
  const std::vector<Door> doors =
      doorsFromList({2.0, -0.1, 2.0, 3.1, 10.0, 5.0, 2.0}, error);  // a wall across the room
  ASSERT_EQ(error, "");
  ASSERT_EQ(doors.size(), 1u);
  const Door& d = doors[0];
  EXPECT_TRUE(d.openAt(0.0));
  EXPECT_TRUE(d.openAt(7.9));
  EXPECT_FALSE(d.openAt(8.0)) << "phase 2 s: closes at 10 - 2";
  EXPECT_FALSE(d.openAt(12.9));
  EXPECT_TRUE(d.openAt(13.0));
  OccupancyWorld w = room();
  EXPECT_GT(w.castRay(1.0, 1.5, 0.0, 10.0), 2.9) << "open: the far wall";
  w.addSegment(d.a.x(), d.a.y(), d.b.x(), d.b.y());
  for (double y = 0.1; y < 3.0; y += 0.07)
    EXPECT_LT(w.castRay(1.0, y, 0.0, 10.0), 1.01) << "closed: no ray through, y " << y;
  EXPECT_TRUE(w.discCollides(2.0, 1.5, 0.2));
  doorsFromList({1.0, 2.0, 3.0}, error);
  EXPECT_NE(error.find("7 numbers"), std::string::npos);
  doorsFromList({0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0}, error);
  EXPECT_NE(error.find("door 1: its ends must differ"), std::string::npos);
}

}  // namespace
}  // namespace sparse_nav::core::sim
