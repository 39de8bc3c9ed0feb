#include "sparse_nav/core/planner/live_obstacles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace sparse_nav::core {
namespace {

// A 10 x 10 m room whose walls are the map; a 0.3 m disc obstacle the map does not know. Scans
// are exact ray casts from a sensor at `origin`, 360 beams.
constexpr double kRoom = 10.0;

double mapDistance(const Eigen::Vector2d& p) {
  return std::min({p.x(), kRoom - p.x(), p.y(), kRoom - p.y()});
}

std::vector<Eigen::Vector2d> scan(const Eigen::Vector2d& origin, const Eigen::Vector2d* disc,
                                  double disc_radius = 0.15) {
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < 360; ++i) {
    const double a = -M_PI + (i + 0.5) * (2.0 * M_PI / 360.0);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    double t = std::numeric_limits<double>::infinity();
    if (u.x() > 1e-12) t = std::min(t, (kRoom - origin.x()) / u.x());
    if (u.x() < -1e-12) t = std::min(t, -origin.x() / u.x());
    if (u.y() > 1e-12) t = std::min(t, (kRoom - origin.y()) / u.y());
    if (u.y() < -1e-12) t = std::min(t, -origin.y() / u.y());
    if (disc) {  // ray-circle intersection
      const Eigen::Vector2d w = origin - *disc;
      const double b = w.dot(u), c = w.squaredNorm() - disc_radius * disc_radius;
      const double disc2 = b * b - c;
      if (disc2 >= 0.0 && -b - std::sqrt(disc2) > 0.0) t = std::min(t, -b - std::sqrt(disc2));
    }
    out.push_back(origin + t * u);
  }
  return out;
}

TEST(LiveObstacles, ReturnsTheMapDoesNotExplainBecomeObstacles) {
  LiveObstacles live{LiveObstaclesConfig()};
  const Eigen::Vector2d origin(2.0, 5.0), disc(4.0, 5.0);
  const auto stats = live.update(origin, scan(origin, &disc), 0.0, mapDistance);
  EXPECT_GT(stats.unexplained, 5);
  ASSERT_GT(live.size(), 3u);
  for (const auto& p : live.points()) {
    EXPECT_NEAR((p - disc).norm(), 0.15, 1e-6) << "only the disc's surface";
    EXPECT_LT(p.x(), disc.x()) << "the side facing the sensor";
  }
  // Walls are explained: an empty room gives nothing.
  LiveObstacles empty{LiveObstaclesConfig()};
  EXPECT_EQ(empty.update(origin, scan(origin, nullptr), 0.0, mapDistance).unexplained, 0);
  EXPECT_EQ(empty.size(), 0u);
}

// The same room and disc moved into negative coordinates (the map frame's origin is anywhere):
// the same obstacle cells, one per point of the disc's surface, and none mixed up. (Under
// UBSan, scripts/sanitize.sh, the cell key of a negative coordinate was a left shift of a
// negative value.)
TEST(LiveObstacles, NegativeCoordinatesGiveTheSameCells) {
  const Eigen::Vector2d shift(-20.0, -30.0);
  LiveObstacles here{LiveObstaclesConfig()}, there{LiveObstaclesConfig()};
  const Eigen::Vector2d origin(2.0, 5.0), disc(4.0, 5.0);
  here.update(origin, scan(origin, &disc), 0.0, mapDistance);
  std::vector<Eigen::Vector2d> shifted = scan(origin, &disc);
  for (auto& p : shifted) p += shift;
  there.update(origin + shift, shifted, 0.0,
               [&](const Eigen::Vector2d& p) { return mapDistance(p - shift); });
  ASSERT_GT(here.size(), 3u);
  EXPECT_EQ(there.size(), here.size());
  for (const auto& p : there.points()) {
    EXPECT_LT(p.x(), 0.0);
    EXPECT_NEAR((p - (disc + shift)).norm(), 0.15, 1e-6);
  }
}

TEST(LiveObstacles, OnlyWithinMaxRange) {
  LiveObstaclesConfig c;
  c.max_range = 1.5;
  LiveObstacles live(c);
  const Eigen::Vector2d origin(2.0, 5.0), disc(4.0, 5.0);  // 1.85 m to its surface
  live.update(origin, scan(origin, &disc), 0.0, mapDistance);
  EXPECT_EQ(live.size(), 0u);
}

TEST(LiveObstacles, ExpireAfterPersistenceStayWhileSeen) {
  LiveObstaclesConfig c;
  c.persistence = 2.0;
  LiveObstacles live(c);
  const Eigen::Vector2d origin(2.0, 5.0), disc(4.0, 5.0);
  for (double t = 0.0; t <= 5.0; t += 0.5) live.update(origin, scan(origin, &disc), t, mapDistance);
  const std::size_t seen = live.size();
  EXPECT_GT(seen, 3u);
  // Nothing more seen of it (the sensor looks elsewhere: no returns at all).
  EXPECT_EQ(live.expire(6.9), 0);
  EXPECT_EQ(live.size(), seen);
  EXPECT_EQ(live.expire(7.1), static_cast<int>(seen));
  EXPECT_EQ(live.size(), 0u);
}

TEST(LiveObstacles, SeenThroughIsDroppedAtOnce) {
  LiveObstacles live{LiveObstaclesConfig()};
  const Eigen::Vector2d origin(2.0, 5.0), disc(4.0, 5.0);
  live.update(origin, scan(origin, &disc), 0.0, mapDistance);
  ASSERT_GT(live.size(), 0u);
  // The disc walked away: the next scan's beams pass where it stood, long before persistence.
  const auto stats = live.update(origin, scan(origin, nullptr), 0.1, mapDistance);
  EXPECT_GT(stats.seen_through, 0);
  EXPECT_EQ(live.size(), 0u);
}

TEST(LiveObstacles, StillThereFromAnotherViewpointIsKept) {
  LiveObstacles live{LiveObstaclesConfig()};
  const Eigen::Vector2d disc(4.0, 5.0);
  live.update({2.0, 5.0}, scan({2.0, 5.0}, &disc), 0.0, mapDistance);
  const std::size_t before = live.size();
  // From the side: the points on the face seen first are now at the disc's silhouette or behind
  // its near face, so no beam passes through them.
  const auto stats = live.update({4.0, 3.0}, scan({4.0, 3.0}, &disc), 0.1, mapDistance);
  EXPECT_EQ(stats.seen_through, 0);
  EXPECT_GE(live.size(), before);
}

TEST(LiveObstacles, AWalkingPersonIsMovingAStaticBoxSeenWhileDrivingIsNot) {
  // A person walks across at 1 m/s in front of a standing sensor.
  LiveObstacles live{LiveObstaclesConfig()};
  const Eigen::Vector2d origin(2.0, 5.0);
  std::size_t fewest_moving = std::numeric_limits<std::size_t>::max();
  for (int i = 0; i <= 10; ++i) {
    const Eigen::Vector2d person(4.0, 3.5 + 0.1 * i);
    live.update(origin, scan(origin, &person, 0.2), 0.1 * i, mapDistance);
    if (i >= 2) fewest_moving = std::min(fewest_moving, live.movingPoints().size());
  }
  const std::size_t moving = fewest_moving;
  EXPECT_GT(moving, 0u) << "every scan after the first steps has moving points";
  for (const auto& p : live.movingPoints())
    EXPECT_LT((p - Eigen::Vector2d(4.0, 4.5)).norm(), 0.2 + 0.1 + 0.01)
        << "on the person, or where its face was one step ago";

  // A box, and the sensor drives past it: new cells along its face, nothing seen through.
  LiveObstacles still{LiveObstaclesConfig()};
  const Eigen::Vector2d box(5.0, 5.0);
  std::size_t any = 0;
  for (int i = 0; i <= 10; ++i) {
    const Eigen::Vector2d sensor(2.0 + 0.15 * i, 4.0);
    still.update(sensor, scan(sensor, &box, 0.15), 0.1 * i, mapDistance);
    any += still.movingPoints().size();
  }
  EXPECT_GT(still.size(), 3u);
  EXPECT_EQ(any, 0u);
  LiveObstaclesConfig bad;
  bad.moving_radius = -1.0;
  EXPECT_NE(bad.validate().find("moving_radius"), std::string::npos);
}

TEST(LiveObstacles, ClockJumpBackClears) {
  LiveObstacles live{LiveObstaclesConfig()};
  const Eigen::Vector2d origin(2.0, 5.0), disc(4.0, 5.0);
  live.update(origin, scan(origin, &disc), 100.0, mapDistance);
  ASSERT_GT(live.size(), 0u);
  const auto stats = live.update(origin, std::vector<Eigen::Vector2d>{}, 10.0, mapDistance);
  EXPECT_TRUE(stats.cleared);
  EXPECT_EQ(live.size(), 0u);
  // Bad input is ignored, never thrown on.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NO_THROW(live.update({nan, 0.0}, scan(origin, &disc), 11.0, mapDistance));
  EXPECT_NO_THROW(live.update(origin, {{nan, nan}, {1.0, 1.0}}, nan, mapDistance));
  EXPECT_EQ(live.size(), 0u);
}

TEST(LiveObstacles, ValidateNamesTheField) {
  LiveObstaclesConfig c;
  EXPECT_EQ(c.validate(), "");
  c.persistence = -1.0;
  EXPECT_NE(c.validate().find("persistence"), std::string::npos);
  EXPECT_THROW(LiveObstacles{c}, std::invalid_argument);
  c = LiveObstaclesConfig();
  c.cell = 0.0;
  EXPECT_NE(c.validate().find("cell"), std::string::npos);
}

}  // namespace
}  // namespace sparse_nav::core
