// Walking people of the simulator core: never through walls, at their speeds, keeping their
// distance from a standing robot, seen by the laser, contacts classified by fault.
#include "sparse_nav/core/sim/walking_people.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "sparse_nav/core/sim/laser_simulator.hpp"

namespace sparse_nav::core::sim {
namespace {

constexpr double kRes = 0.05;

/// Two rooms of 6 x 4 m joined by a 1.2 m door in a one-cell wall at x = 6; walls all round.
std::shared_ptr<OccupancyWorld> twoRooms() {
  auto w = std::make_shared<OccupancyWorld>();
  w->resolution = kRes;
  w->origin_x = -0.1;
  w->origin_y = -0.1;
  w->width = static_cast<int>(std::round(12.2 / kRes));
  w->height = static_cast<int>(std::round(4.2 / kRes));
  w->occupied.assign(static_cast<std::size_t>(w->width * w->height), 0);
  for (int cy = 0; cy < w->height; ++cy)
    for (int cx = 0; cx < w->width; ++cx) {
      const double x = w->origin_x + (cx + 0.5) * kRes, y = w->origin_y + (cy + 0.5) * kRes;
      const bool border = x < 0.0 || x > 12.0 || y < 0.0 || y > 4.0;
      const bool wall = std::abs(x - 6.0) < 0.03 && !(y > 1.4 && y < 2.6);
      if (border || wall) w->occupied[static_cast<std::size_t>(cy * w->width + cx)] = 1;
    }
  return w;
}

TEST(RayDiscDistance, HitsMissesAndInside) {
  const Disc d{{3.0, 0.0}, 0.5};
  EXPECT_NEAR(rayDiscDistance({0.0, 0.0}, {1.0, 0.0}, d), 2.5, 1e-12);
  EXPECT_TRUE(std::isinf(rayDiscDistance({0.0, 0.0}, {-1.0, 0.0}, d))) << "behind";
  EXPECT_TRUE(std::isinf(rayDiscDistance({0.0, 1.0}, {1.0, 0.0}, d))) << "passes beside";
  EXPECT_EQ(rayDiscDistance({3.1, 0.0}, {1.0, 0.0}, d), 0.0) << "inside";
}

TEST(WalkingPeople, WalkThroughTheDoorNeverThroughWallsAtTheirSpeeds) {
  const auto world = twoRooms();
  WalkingPeopleConfig c;
  c.count = 4;
  c.seed = 7;
  WalkingPeople people(c, world, {1.0, 1.0}, 0.25);
  const double dt = 0.05;
  double walked = 0.0;
  bool crossed = false;
  std::vector<int> side(4);
  for (int i = 0; i < 4; ++i) side[i] = people.people()[i].position.x() < 6.0 ? 0 : 1;
  for (double t = 0.0; t < 600.0; t += dt) {
    people.step(t, dt, {1.0, 1.0});
    for (int i = 0; i < 4; ++i) {
      const Person& p = people.people()[i];
      ASSERT_FALSE(world->discCollides(p.position.x(), p.position.y(), c.radius - 1e-6))
          << "person " << i << " in a wall at t = " << t;
      const double speed = p.velocity.norm();
      ASSERT_LE(speed, c.max_speed + 1e-9);
      walked += speed * dt;
      crossed = crossed || (p.position.x() < 6.0 ? 0 : 1) != side[i];
    }
  }
  EXPECT_GT(walked, 4 * 600.0 * c.min_speed * 0.3) << "they walk most of the time";
  EXPECT_TRUE(crossed) << "someone went through the door to the other room";
}

TEST(WalkingPeople, KeepTheirDistanceFromAStandingRobot) {
  const auto world = twoRooms();
  WalkingPeopleConfig c;
  c.count = 6;
  c.seed = 3;
  const Pose2 robot(3.0, 2.0, 0.0);
  WalkingPeople people(c, world, robot.translation(), 0.25);
  PeopleContacts contacts(0.25);
  double nearest = 1e9;
  for (double t = 0.0; t < 900.0; t += 0.05) {
    people.step(t, 0.05, robot.translation());
    contacts.update(robot, 0.0, people.people(), c.radius);
    for (const Person& p : people.people())
      nearest = std::min(nearest, (p.position - robot.translation()).norm());
  }
  EXPECT_EQ(contacts.counts().total(), 0u);
  EXPECT_GT(nearest, 0.25 + c.radius);
  EXPECT_LT(nearest, 1.5) << "they did come near (the test means something)";
}

TEST(WalkingPeople, SameSeedSameWalk) {
  const auto world = twoRooms();
  WalkingPeopleConfig c;
  c.seed = 11;
  WalkingPeople a(c, world, {1.0, 1.0}, 0.25), b(c, world, {1.0, 1.0}, 0.25);
  for (double t = 0.0; t < 60.0; t += 0.05) {
    a.step(t, 0.05, {1.0, 1.0});
    b.step(t, 0.05, {1.0, 1.0});
  }
  for (int i = 0; i < c.count; ++i) EXPECT_EQ(a.people()[i].position, b.people()[i].position);
  WalkingPeopleConfig bad = c;
  bad.max_speed = 0.1;  // below min_speed
  EXPECT_THROW(WalkingPeople(bad, world, {1.0, 1.0}, 0.25), std::invalid_argument);
}

TEST(PeopleContacts, WhoseFault) {
  PeopleContacts contacts(0.25);
  Person standing;
  standing.position = {0.4, 0.0};  // touching a robot at the origin (0.25 + 0.2 > 0.4)
  contacts.update(Pose2(0.0, 0.0, 0.0), 0.3, {standing}, 0.2);  // driving at it
  EXPECT_EQ(contacts.counts().robot_fault, 1u);
  EXPECT_EQ(contacts.counts().robot_fault_standing, 1u);
  contacts.update(Pose2(0.0, 0.0, 0.0), 0.3, {standing}, 0.2);
  EXPECT_EQ(contacts.counts().robot_fault, 1u) << "one contact, counted once";

  PeopleContacts other(0.25);
  Person walker;
  walker.position = {0.4, 0.0};
  walker.velocity = {-1.0, 0.0};                           // walking into the robot
  other.update(Pose2(0.0, 0.0, 0.0), 0.0, {walker}, 0.2);  // which stands
  EXPECT_EQ(other.counts().person_fault, 1u);
  EXPECT_EQ(other.counts().robot_fault, 0u);
  Person behind;
  behind.position = {3.0, 0.0};
  other.update(Pose2(0.0, 0.0, 0.0), 0.0, {behind}, 0.2);  // apart
  behind.position = {-0.4, 0.0};
  other.update(Pose2(0.0, 0.0, 0.0), -0.1, {behind}, 0.2);  // backing into someone
  EXPECT_EQ(other.counts().total(), 2u) << "a new contact after separating";
  EXPECT_EQ(other.counts().robot_fault, 1u) << "backing into a person is the robot's fault";
}

TEST(LaserSimulator, SeesAPersonInFrontOfTheWall) {
  const auto world = twoRooms();
  LaserSimConfig lc;
  lc.noise_sigma = 0.0;
  lc.mounting = Pose2(0.0, 0.0, 0.0);
  LaserSimulator laser(lc, 1);
  const Pose2 base(1.0, 1.0, 0.0);  // beside the door
  const LaserScan without = laser.scan(*world, base, 0.0);
  const LaserScan with = laser.scan(*world, base, 0.0, {Disc{{3.0, 1.0}, 0.2}});
  // The beam straight ahead (angle 0 is beam beams/2 of a full circle starting at -pi).
  const std::size_t ahead = static_cast<std::size_t>(lc.beams / 2);
  EXPECT_NEAR(without.ranges[ahead], 4.95, 0.06) << "the wall at x = 5.97";
  EXPECT_NEAR(with.ranges[ahead], 1.8, 1e-5) << "the person's edge";
  EXPECT_NEAR(with.ranges[0], without.ranges[0], 1e-6) << "behind: unchanged";
}

}  // namespace
}  // namespace sparse_nav::core::sim
