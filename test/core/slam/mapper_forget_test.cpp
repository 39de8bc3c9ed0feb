// The map keeps up (issue 13 item 4): map points the laser sees through leave the map (a person
// who stood still), static structure stays, and removing points leaves the nearest-point field
// exactly as if they had never been added (map_point_removal.hpp; mapper_forget.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sparse_nav/core/slam/map_point_removal.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;
using testing::Segment;

using testing::scanAt;

/// Drives east along y = 1 and back along y = 4.7, 0.1 m steps; with `person`, a 0.4 m square
/// stands at (4, 3) for the first `person_scans` scans.
struct MapCount {
  std::size_t points = 0, near_person = 0, near_walls = 0, forgotten = 0;
};
MapCount drive(bool forget, int person_scans) {
  MapperConfig c;
  c.forget_seen_through = forget;
  Mapper mapper(c);
  std::mt19937 rng(3);
  const std::vector<Segment> still = testing::roomWithTwoBoxes();
  std::vector<Segment> with_person = still;
  testing::addBox(with_person, {3.8, 2.8}, {4.2, 3.2});
  const std::vector<Pose2> path = testing::thereAndBack();
  int k = 0;
  for (const Pose2& p : path) {
    const auto& world = k < person_scans ? with_person : still;
    mapper.processScan(scanAt(world, p, 0.1 * k, rng), p);
    ++k;
  }
  MapCount r;
  r.points = mapper.map().size();
  r.forgotten = mapper.counters().forgotten;
  for (const auto& p : mapper.map().points()) {
    const Vec q = p.position;
    if (std::abs(q.x() - 4.0) < 0.35 && std::abs(q.y() - 3.0) < 0.35) ++r.near_person;
    r.near_walls += testing::distanceToSegments(still, q) < 0.1;
  }
  return r;
}

TEST(MapperForget, APersonWhoStoodStillLeavesNoWallStaticStructureStays) {
  const MapCount kept = drive(false, 25);  // the person stands there for the first 2.5 m
  const MapCount forgot = drive(true, 25);
  const MapCount never = drive(true, 0);
  ASSERT_GT(kept.near_person, 2u) << "without forgetting the person stays in the map";
  EXPECT_EQ(forgot.near_person, 0u) << "seen through once it had gone";
  EXPECT_GE(forgot.forgotten, kept.near_person);
  // The walls and boxes: as many points as without a person (within a few).
  EXPECT_NEAR(static_cast<double>(forgot.near_walls), static_cast<double>(never.near_walls), 3.0);
  EXPECT_NEAR(static_cast<double>(never.near_walls), static_cast<double>(kept.near_walls), 3.0);
  // Nothing static was forgotten in the room without a person: no beam passes behind a wall.
  EXPECT_LE(never.forgotten, 2u);
}

/// The same drive with forgetting and the hold on; a 0.4 m box stands at (4, 3) all along, but
/// seen from the way back (y = 4.7) its face returns nothing (a dark or glossy surface, glass):
/// those beams report no return. Returns the box's points left in the map.
std::size_t darkBox() {
  MapperConfig c;
  c.forget_seen_through = true;
  c.hold_in_free_space = true;
  Mapper mapper(c);
  std::mt19937 rng(3);
  std::vector<Segment> world = testing::roomWithTwoBoxes();
  const std::vector<Segment> room = world;
  testing::addBox(world, {3.8, 2.8}, {4.2, 3.2});
  const std::vector<Pose2> path = testing::thereAndBack();
  int k = 0;
  for (const Pose2& p : path) {
    LaserScan scan = scanAt(world, p, 0.1 * k, rng);
    if (p.y > 4.0)
      for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
        const double a = p.yaw + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
        const Vec dir(std::cos(a), std::sin(a));
        // The beam's return is the box's, not the room's: none.
        if (testing::castRay(world, p.translation(), dir) <
            testing::castRay(room, p.translation(), dir) - 1e-6)
          scan.ranges[i] = static_cast<float>(scan.range_max);
      }
    mapper.processScan(scan, p);
    ++k;
  }
  std::size_t near_box = 0;
  for (const auto& p : mapper.map().points())
    if (std::abs(p.position.x() - 4.0) < 0.35 && std::abs(p.position.y() - 3.0) < 0.35) ++near_box;
  return near_box;
}

TEST(MapperForget, ABeamWithoutAReturnIsNoEvidenceThatThePointIsGone) {
  // Mapped from the south on the way out; from the north its beams return nothing and pass
  // "through" the south face's points. A beam without a return does not say the box has gone
  // (session 17: on edmonton such beams took wall points out, and the hold kept them out).
  EXPECT_GT(darkBox(), 2u);
}

TEST(MapPointRemoval, TheFieldIsAsIfThePointsHadNeverBeenAdded) {
  NearestPointFieldConfig fc;
  fc.segment_half_length = 0.1;
  SparsePointMap2 map;
  NearestPointField field(fc);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 6.0), a(-M_PI, M_PI);
  auto position = [&map](std::int32_t j) {
    return map.point(static_cast<std::uint32_t>(j)).position;
  };
  for (int i = 0; i < 400; ++i) {
    const Vec p(u(rng), u(rng));
    const double t = a(rng);
    if (const auto index = map.insert(p, p, Vec(std::cos(t), std::sin(t)), 0))
      field.addPoint(p, static_cast<std::int32_t>(*index), position, map.point(*index).normal);
  }
  std::vector<bool> remove(map.size(), false);
  for (std::size_t i = 0; i < remove.size(); i += 3) remove[i] = true;
  std::vector<std::uint32_t> tag(map.size());
  for (std::size_t i = 0; i < tag.size(); ++i) tag[i] = static_cast<std::uint32_t>(i);
  std::vector<std::uint32_t> expected_tags;
  for (std::size_t i = 0; i < tag.size(); ++i)
    if (!remove[i]) expected_tags.push_back(tag[i]);
  removeMapPoints(map, field, remove,
                  [&](std::uint32_t from, std::uint32_t to) { tag[to] = tag[from]; });
  tag.resize(map.size());
  ASSERT_EQ(map.size(), expected_tags.size());
  std::sort(tag.begin(), tag.end());
  EXPECT_EQ(tag, expected_tags) << "per-point data followed the moves";

  NearestPointField fresh(fc);
  for (std::uint32_t i = 0; i < map.size(); ++i)
    fresh.addPoint(map.point(i).position, static_cast<std::int32_t>(i), position,
                   map.point(i).normal);
  int compared = 0;
  for (double y = -0.5; y < 6.5; y += 0.05)
    for (double x = -0.5; x < 6.5; x += 0.05) {
      const Vec q(x + 0.01, y + 0.01);
      const std::int32_t i = field.nearestIndex(q), j = fresh.nearestIndex(q);
      ASSERT_EQ(i < 0, j < 0) << q.transpose();
      if (i >= 0) {
        // The same distance (equidistant points may differ in index).
        EXPECT_NEAR((position(i) - q).norm(), (position(j) - q).norm(), 1e-12);
        ++compared;
      }
      const int gx = TiledGrid<std::int32_t>::globalCell(q.x(), 1.0 / fc.resolution);
      const int gy = TiledGrid<std::int32_t>::globalCell(q.y(), 1.0 / fc.resolution);
      ASSERT_EQ(field.scores().atGlobal(gx, gy), fresh.scores().atGlobal(gx, gy)) << q.transpose();
      // The coarse grid pools kCoarseFactor x kCoarseFactor fine cells (floor division).
      const int k = NearestPointField::kCoarseFactor;
      const int cx = static_cast<int>(std::floor(static_cast<double>(gx) / k));
      const int cy = static_cast<int>(std::floor(static_cast<double>(gy) / k));
      ASSERT_EQ(field.coarseScores().atGlobal(cx, cy), fresh.coarseScores().atGlobal(cx, cy));
    }
  EXPECT_GT(compared, 1000);
}

}  // namespace
}  // namespace sparse_nav::core
