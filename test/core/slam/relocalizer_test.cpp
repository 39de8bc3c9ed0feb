// The relocalizer's pieces (issue 14 item 4, issue 12): the free-space mask of where the robot
// may stand (same answer, less work), the distinct hypotheses of a symmetric room, and the view
// check that refuses a place whose map points the scan sees through.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/relocalizer.hpp"
#include "sparse_nav/core/slam/relocalizer_check.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;
using testing::Segment;

/// A 12 x 8 m room with four interior boxes (not symmetric).
std::vector<Segment> roomWithBoxes() {
  std::vector<Segment> s;
  testing::addBox(s, {0.0, 0.0}, {12.0, 8.0});
  testing::addBox(s, {2.0, 1.5}, {2.6, 2.1});
  testing::addBox(s, {5.5, 3.5}, {6.3, 4.0});
  testing::addBox(s, {3.5, 5.3}, {4.0, 5.9});
  testing::addBox(s, {9.0, 2.0}, {9.8, 2.6});
  return s;
}

/// Map points every 0.1 m along the walls (no normals), and the field over them.
struct WorldMap {
  SparsePointMap2 map;
  NearestPointField field;
  explicit WorldMap(const std::vector<Segment>& world) : map(SparsePointMap2::Config{0.1}) {
    for (const Segment& s : world)
      for (double u = 0.0; u <= 1.0; u += 0.005) {
        const Vec p = s.a + u * (s.b - s.a);
        if (const auto i = map.insert(p, p, Vec::Zero(), 0))
          field.addPoint(p, static_cast<std::int32_t>(*i), [this](std::int32_t j) {
            return map.point(static_cast<std::uint32_t>(j)).position;
          });
      }
  }
};

double xyError(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double yawError(const Pose2& a, const Pose2& b) { return std::abs(normalizeAngle(a.yaw - b.yaw)); }

TEST(Relocalizer, FreeSpaceMaskKeepsTheAnswerAndCutsTheWork) {
  std::mt19937 rng(7);
  const auto world = roomWithBoxes();
  const WorldMap wm(world);
  // Free space as the mapping run saw it: scans from a few places inside the room.
  FreeSpaceGrid free;
  for (const Pose2& p : {Pose2(1.0, 1.0, 0.0), Pose2(7.0, 1.0, 1.0), Pose2(11.0, 7.0, 3.0),
                         Pose2(1.0, 7.0, -1.0), Pose2(7.5, 5.5, 2.0)}) {
    const ScanPoints sp = scanToPoints(testing::scanAt(world, p, 0.0, rng), ScanPointsConfig());
    std::vector<Vec> ends;
    for (const Vec& q : sp.points) ends.push_back(p.transform(q));
    free.addScan(p.translation(), ends);
  }
  const ScorePyramid plain(wm.field.coarseScores(), 6);
  const ScorePyramid masked(wm.field.coarseScores(), 6, free, 0.5);
  EXPECT_FALSE(plain.hasAllowed());
  ASSERT_TRUE(masked.hasAllowed());
  EXPECT_LT(masked.allowedShare(), 0.9);  // the padding and the walls' outside are cut
  EXPECT_GT(masked.allowedShare(), 0.1);
  // Off: no mask (a negative margin, or a map without free space).
  EXPECT_FALSE(ScorePyramid(wm.field.coarseScores(), 6, free, -1.0).hasAllowed());
  EXPECT_FALSE(ScorePyramid(wm.field.coarseScores(), 6, FreeSpaceGrid(), 0.5).hasAllowed());

  const Pose2 truth(8.3, 5.1, -2.2);
  const ScanPoints sp = scanToPoints(testing::scanAt(world, truth, 0.0, rng), ScanPointsConfig());
  const RelocalizationResult a = relocalize(sp.points, plain, wholeMapWindow(plain), {});
  const RelocalizationResult b = relocalize(sp.points, masked, wholeMapWindow(masked), {});
  std::printf("relocalize: %ld nodes without the free-space mask, %ld with (allowed %.2f)\n",
              a.nodes, b.nodes, masked.allowedShare());
  ASSERT_FALSE(a.candidates.empty());
  ASSERT_FALSE(b.candidates.empty());
  EXPECT_LT(xyError(b.pose, truth), 0.15);
  EXPECT_LT(yawError(b.pose, truth), 0.03);
  // The same best leaf: the mask only removes translations where the robot cannot stand.
  EXPECT_NEAR(a.pose.x, b.pose.x, 1e-9);
  EXPECT_NEAR(a.pose.y, b.pose.y, 1e-9);
  EXPECT_NEAR(a.score, b.score, 1e-12);
  EXPECT_LE(b.candidates.size(), a.candidates.size());
  EXPECT_LT(b.nodes, a.nodes);
}

TEST(Relocalizer, SymmetricRoomGivesBothPlacesAsDistinctCandidates) {
  std::mt19937 rng(3);
  std::vector<Segment> empty;
  testing::addBox(empty, {0.0, 0.0}, {8.0, 6.0});
  const WorldMap wm(empty);
  const ScorePyramid pyr(wm.field.coarseScores(), 6);
  const Pose2 truth(5.3, 2.7, 2.5);
  const Pose2 mirror(8.0 - truth.x, 6.0 - truth.y, normalizeAngle(truth.yaw + M_PI));
  const ScanPoints sp = scanToPoints(testing::scanAt(empty, truth, 0.0, rng), ScanPointsConfig());
  RelocalizerConfig config;
  const RelocalizationResult r = relocalize(sp.points, pyr, wholeMapWindow(pyr), config);
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.ambiguous);
  ASSERT_GE(r.candidates.size(), 2u);
  EXPECT_LE(static_cast<int>(r.candidates.size()), config.max_candidates);
  // Best first, each at least ambiguity_ratio of the best, pairwise distinct.
  for (std::size_t k = 1; k < r.candidates.size(); ++k) {
    EXPECT_LE(r.candidates[k].score, r.candidates[k - 1].score);
    EXPECT_GE(r.candidates[k].score, config.ambiguity_ratio * r.score - 1e-9);
    for (std::size_t q = 0; q < k; ++q)
      EXPECT_TRUE(xyError(r.candidates[k].pose, r.candidates[q].pose) > config.ambiguity_xy ||
                  yawError(r.candidates[k].pose, r.candidates[q].pose) > config.ambiguity_yaw);
  }
  // The true pose and its half turn about the room's centre are both among them.
  auto among = [&](const Pose2& p) {
    for (const RelocalizationCandidate& c : r.candidates)
      if (xyError(c.pose, p) < 0.15 && yawError(c.pose, p) < 0.03) return true;
    return false;
  };
  EXPECT_TRUE(among(truth));
  EXPECT_TRUE(among(mirror));
  EXPECT_EQ(r.second_score, r.candidates[1].score);
}

TEST(ViewCheck, RightPlaceHitsTheMapAndAPlaceWithAWallMissingIsSeenThrough) {
  std::mt19937 rng(5);
  const auto world = roomWithBoxes();
  const WorldMap wm(world);
  const Pose2 truth(4.5, 3.0, 0.4);
  const ViewCheckConfig config;
  EXPECT_TRUE(config.validate().empty());
  const std::vector<ScanPoints> here = {
      scanToPoints(testing::scanAt(world, truth, 0.0, rng), ScanPointsConfig())};
  const ViewCheck right = checkView(wm.map, truth, here, config);
  std::printf("view check at the right place: %d hit, %d seen through\n", right.hit,
              right.seen_through);
  EXPECT_GT(right.hit, 100);
  EXPECT_LT(right.seenThroughShare(), 0.02);

  // The same pose in a look-alike room: the same walls, but the boxes are not there. Its scan
  // matches the map's walls; the beams pass where the map has the boxes.
  std::vector<Segment> bare;
  testing::addBox(bare, {0.0, 0.0}, {12.0, 8.0});
  const std::vector<ScanPoints> there = {
      scanToPoints(testing::scanAt(bare, truth, 0.0, rng), ScanPointsConfig())};
  const ViewCheck wrong = checkView(wm.map, truth, there, config);
  std::printf("view check in the room without boxes: %d hit, %d seen through\n", wrong.hit,
              wrong.seen_through);
  EXPECT_GT(wrong.seen_through, 10);
  EXPECT_GT(wrong.seenThroughShare(), 0.05);

  // A map point in a gap of the scan, or beyond max_range, counts for nothing.
  ViewCheckConfig near = config;
  near.max_range = 0.5;
  EXPECT_EQ(checkView(wm.map, truth, there, near).hit +
                checkView(wm.map, truth, there, near).seen_through,
            0);
  EXPECT_FALSE(ViewCheckConfig{0.0}.validate().empty());
}

}  // namespace
}  // namespace sparse_nav::core
