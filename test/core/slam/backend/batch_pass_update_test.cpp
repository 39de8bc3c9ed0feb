// BatchPass::updateMap / adoptInPlace (issue 14: the online correction's map update follows the
// change): the scans that moved taken out and inserted again, against rebuild()'s whole run.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include "room_lap.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using testing::Segment;

using testing::lap;
using testing::odometryOf;
using testing::roomWorld;

/// A lap round the room's middle (160 scans, 0.1 m apart), mapped by the front end with a
/// drifting odometry and recorded.
struct LapRun {
  MapperConfig config;
  std::unique_ptr<Mapper> front;
  BatchPass record;
};

LapRun mappedLap(const MapperConfig& config = MapperConfig()) {
  const std::vector<Segment> world = roomWorld();
  const std::vector<Pose2> truth = lap();
  const std::vector<Pose2> odometry = odometryOf(truth);
  LapRun r;
  r.config = config;
  r.front = std::make_unique<Mapper>(config);
  std::mt19937 rng(3);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const LaserScan scan = testing::scanAt(world, truth[i], 0.1 * static_cast<double>(i), rng);
    const ScanUpdate up = r.front->processScan(scan, odometry[i]);
    r.record.record(scan, up, odometry[i], *r.front);
  }
  return r;
}

/// The map's points as (keyframe, local x, local y, x, y), sorted: the same set whatever the
/// order of insertion and removal left them in.
using PointRow = std::tuple<std::uint32_t, double, double, double, double>;
std::vector<PointRow> pointRows(const Mapper& m) {
  std::vector<PointRow> rows;
  for (const auto& p : m.map().points())
    rows.emplace_back(p.keyframe, p.local.x(), p.local.y(), p.position.x(), p.position.y());
  std::sort(rows.begin(), rows.end());
  return rows;
}

void expectSameMap(const Mapper& a, const Mapper& b) {
  const std::vector<PointRow> ra = pointRows(a), rb = pointRows(b);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    ASSERT_EQ(std::get<0>(ra[i]), std::get<0>(rb[i])) << i;
    ASSERT_NEAR(std::get<3>(ra[i]), std::get<3>(rb[i]), 1e-9) << i;
    ASSERT_NEAR(std::get<4>(ra[i]), std::get<4>(rb[i]), 1e-9) << i;
  }
  // The same keyframes and trajectory.
  const MapSnapshot sa = a.snapshot(), sb = b.snapshot();
  ASSERT_EQ(sa.keyframes.size(), sb.keyframes.size());
  for (std::size_t k = 0; k < sa.keyframes.size(); ++k)
    EXPECT_EQ(sa.keyframes[k].id, sb.keyframes[k].id);
  ASSERT_EQ(a.trajectory().size(), b.trajectory().size());
  // The same free space, cell by cell over both windows (the updated window may be larger).
  const auto& ga = a.freeSpace().grid();
  const auto& gb = b.freeSpace().grid();
  const double res = a.freeSpace().config().resolution;
  // Counts are exact below the 255 cap (FreeSpaceGrid::removeScan): a cell may differ only
  // where the updated map kept a capped count, and what the map's users read (observed free:
  // > 0; the free-space conflict: >= 2) never differs.
  int differ = 0, uncapped = 0, observed = 0;
  for (int y = std::min(ga.minY(), gb.minY());
       y < std::max(ga.minY() + ga.height(), gb.minY() + gb.height()); ++y)
    for (int x = std::min(ga.minX(), gb.minX());
         x < std::max(ga.minX() + ga.width(), gb.minX() + gb.width()); ++x) {
      const Eigen::Vector2d c((x + 0.5) * res, (y + 0.5) * res);
      const int ca = a.freeSpace().freeCount(c), cb = b.freeSpace().freeCount(c);
      if (ca == cb) continue;
      ++differ;
      if (ca != 255 && cb != 255) ++uncapped;
      if ((ca > 0) != (cb > 0) || (ca >= 2) != (cb >= 2)) ++observed;
    }
  EXPECT_EQ(uncapped, 0) << differ << " cells differ";
  EXPECT_EQ(observed, 0) << differ << " cells differ";
  // The same nearest-point field: the nearest point's distance at a lattice of queries.
  for (double y = -4.5; y <= 4.5; y += 0.13)
    for (double x = -6.5; x <= 6.5; x += 0.13) {
      const Eigen::Vector2d q(x, y);
      const std::int32_t ia = a.field().nearestIndex(q), ib = b.field().nearestIndex(q);
      ASSERT_EQ(ia < 0, ib < 0) << x << " " << y;
      if (ia < 0) continue;
      const double da = (a.map().point(static_cast<std::uint32_t>(ia)).position - q).norm();
      const double db = (b.map().point(static_cast<std::uint32_t>(ib)).position - q).norm();
      ASSERT_NEAR(da, db, 1e-9) << x << " " << y;
    }
}

/// The record's poses with the scans from `from` on moved by `move` (about the scan `from`).
std::vector<Pose2> corrected(const std::vector<Pose2>& poses, std::size_t from, const Pose2& move) {
  std::vector<Pose2> out = poses;
  const Pose2 pivot = poses[from];
  for (std::size_t k = from; k < out.size(); ++k)
    out[k] = pivot * move * Pose2::between(pivot, poses[k]);
  return out;
}

TEST(BatchPassUpdate, NothingMovedChangesNothing) {
  const LapRun run = mappedLap();
  BatchPassResult r = run.record.rebuild(run.config, run.record.poses());
  const BatchPassResult full = run.record.rebuild(run.config, run.record.poses());
  const MapUpdateStats st = run.record.updateMap(*r.map, run.record.poses());
  ASSERT_TRUE(st.updated);
  EXPECT_EQ(st.reinserted, 0u);
  EXPECT_EQ(st.first, 160u);
  EXPECT_EQ(st.points_removed, 0u);
  expectSameMap(*r.map, *full.map);
}

TEST(BatchPassUpdate, MovedScansEqualTheFullRebuild) {
  const LapRun run = mappedLap();
  BatchPassResult r = run.record.rebuild(run.config, run.record.poses());
  const std::vector<Pose2> poses = corrected(run.record.poses(), 90, Pose2(0.3, -0.2, 0.08));
  const BatchPassResult full = run.record.rebuild(run.config, poses);
  const std::size_t before = r.map->map().size();
  const MapUpdateStats st = run.record.updateMap(*r.map, poses);
  ASSERT_TRUE(st.updated);
  EXPECT_EQ(st.first, 90u);
  EXPECT_EQ(st.reinserted, 70u);
  EXPECT_GT(st.points_removed, 0u);
  EXPECT_EQ(st.points_before, before);
  EXPECT_EQ(st.points_after, r.map->map().size());
  expectSameMap(*r.map, *full.map);
  // The moved scans' points sit at their corrected poses.
  std::size_t moved_points = 0;
  for (const auto& p : r.map->map().points()) {
    const Eigen::Vector2d at = poses[p.keyframe].transform(p.local);
    ASSERT_NEAR((at - p.position).norm(), 0.0, 1e-9);
    moved_points += p.keyframe >= 90 ? 1 : 0;
  }
  EXPECT_GT(moved_points, 0u);
  EXPECT_EQ(r.map->trajectory()[120].x, poses[120].x);
}

TEST(BatchPassUpdate, MostScansMovedStartsOver) {
  const LapRun run = mappedLap();
  BatchPassResult r = run.record.rebuild(run.config, run.record.poses());
  const std::vector<Pose2> poses = corrected(run.record.poses(), 10, Pose2(0.2, 0.1, 0.02));
  const MapUpdateStats st = run.record.updateMap(*r.map, poses);
  ASSERT_TRUE(st.updated);
  EXPECT_TRUE(st.from_scratch);
  EXPECT_EQ(st.first, 0u);
  const BatchPassResult full = run.record.rebuild(run.config, poses);
  expectSameMap(*r.map, *full.map);
  // From scratch the free space is the rebuild's exactly, its window included.
  EXPECT_EQ(r.map->snapshot().free_cells, full.map->snapshot().free_cells);
}

TEST(BatchPassUpdate, NoTwoPointsWithinEpsD) {
  const LapRun run = mappedLap();
  BatchPassResult r = run.record.rebuild(run.config, run.record.poses());
  // A small move: the re-inserted points land among their own old places and the prefix's.
  const std::vector<Pose2> poses = corrected(run.record.poses(), 40, Pose2(0.05, 0.04, 0.01));
  ASSERT_TRUE(run.record.updateMap(*r.map, poses).updated);
  const double eps = run.config.map.eps_d;
  std::vector<std::uint32_t> near;
  for (std::uint32_t i = 0; i < r.map->map().size(); ++i) {
    near.clear();
    r.map->map().radiusSearch(r.map->map().point(i).position, 0.999 * eps, near);
    ASSERT_EQ(near.size(), 1u) << "point " << i << " has a neighbour within eps_D";
  }
}

TEST(BatchPassUpdate, ScansWithinTheToleranceKeepTheirPoints) {
  const LapRun run = mappedLap();
  BatchPassResult r = run.record.rebuild(run.config, run.record.poses());
  const std::vector<Pose2> old_traj = r.map->trajectory();
  // Scans 0..59 move by 5 mm (under the 1 cm tolerance), 60.. by 0.25 m.
  std::vector<Pose2> poses = run.record.poses();
  for (std::size_t k = 0; k < 60; ++k) poses[k].x += 0.005;
  poses = corrected(poses, 60, Pose2(0.25, 0.0, 0.0));
  const MapUpdateStats st = run.record.updateMap(*r.map, poses);
  ASSERT_TRUE(st.updated);
  EXPECT_EQ(st.first, 60u);
  for (const auto& p : r.map->map().points()) {
    const Pose2& at = p.keyframe < 60 ? old_traj[p.keyframe] : poses[p.keyframe];
    ASSERT_NEAR((at.transform(p.local) - p.position).norm(), 0.0, 1e-9);
  }
  // With no tolerance every scan is re-inserted.
  MapUpdateTolerance exact;
  exact.xy = exact.yaw = 0.0;
  EXPECT_EQ(run.record.updateMap(*r.map, poses, exact).first, 0u);
}

TEST(BatchPassUpdate, AppendsTheScansTheMapDidNotHave) {
  const LapRun run = mappedLap();
  std::vector<Pose2> first100(run.record.poses().begin(), run.record.poses().begin() + 100);
  BatchPassResult r = run.record.rebuild(run.config, first100);
  const std::vector<Pose2> poses = corrected(run.record.poses(), 70, Pose2(-0.1, 0.2, -0.05));
  const MapUpdateStats st = run.record.updateMap(*r.map, poses);
  ASSERT_TRUE(st.updated);
  EXPECT_EQ(st.reinserted, 30u);
  EXPECT_EQ(st.appended, 60u);
  expectSameMap(*r.map, *run.record.rebuild(run.config, poses).map);
  // Fewer poses than the map has scans: refused, nothing changes.
  const std::size_t points = r.map->map().size();
  EXPECT_FALSE(run.record.updateMap(*r.map, first100).updated);
  EXPECT_EQ(r.map->map().size(), points);
}

TEST(BatchPassUpdate, RefusedWhereARewindCannotBeExact) {
  MapperConfig forget;
  forget.forget_seen_through = true;
  const LapRun run = mappedLap(forget);
  BatchPassResult r = run.record.rebuild(run.config, run.record.poses());
  const std::vector<Pose2> poses = corrected(run.record.poses(), 90, Pose2(0.3, 0.0, 0.0));
  const std::size_t points = r.map->map().size();
  EXPECT_FALSE(run.record.updateMap(*r.map, poses).updated) << "a forgotten point cannot return";
  EXPECT_EQ(r.map->map().size(), points);

  const LapRun plain = mappedLap();
  BatchPassResult t = plain.record.rebuild(plain.config, plain.record.poses());
  t.map->trimTrajectory(50);
  EXPECT_FALSE(plain.record.updateMap(*t.map, poses).updated) << "entries no longer keyframes";
}

TEST(BatchPassUpdate, AdoptInPlaceMovesTheFrontEndsMapAndPose) {
  LapRun run = mappedLap();
  const Pose2 pose_before = run.front->pose();
  std::vector<Pose2> poses = corrected(run.record.poses(), 100, Pose2(0.2, 0.1, 0.03));
  poses.resize(150);  // the back end corrected 150 scans; 10 came since
  const std::vector<Pose2> old = run.record.poses();
  MapUpdateStats st;
  const std::optional<Pose2> c = run.record.adoptInPlace(*run.front, poses, {}, &st);
  ASSERT_TRUE(c.has_value());
  ASSERT_TRUE(st.updated);
  EXPECT_LE(st.first, 100u);
  // The scans after the corrected ones ride on the last corrected one, as adopt() moves them.
  const Pose2 expect = poses[149] * old[149].inverse() * old[159];
  EXPECT_NEAR(run.record.poses()[159].x, expect.x, 1e-9);
  EXPECT_NEAR(run.front->trajectory()[159].y, expect.y, 1e-9);
  const Pose2 moved = *c * pose_before;
  EXPECT_NEAR(run.front->pose().x, moved.x, 1e-9);
  EXPECT_NEAR(run.front->pose().yaw, moved.yaw, 1e-9);
  // The front end's map is now the record's rebuilt at the new poses (from the first moved
  // scan on; the front end's own placement before it).
  for (const auto& p : run.front->map().points()) {
    if (p.keyframe >= st.first) {
      ASSERT_NEAR((run.record.poses()[p.keyframe].transform(p.local) - p.position).norm(), 0.0,
                  1e-9);
    }
  }
}

}  // namespace
}  // namespace sparse_nav::core
