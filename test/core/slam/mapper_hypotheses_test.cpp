// Relocalization among look-alike places (issue 12, issue 14 item 4; mapper_hypotheses.cpp):
// a room that is symmetric but for one small box gives a first scan that cannot tell the right
// place from its half turn (ambiguity ratio), and the next scans can; an exactly symmetric room
// never can, and stays without an answer; a requested search whose answer the next scan refutes
// is requested again (the whole map at every heading), not searched near the refuted answer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;
using testing::scanAt;
using testing::Segment;

double xyError(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

/// An 8 x 6 m room, symmetric under a half turn about its centre, with (`box`) or without one
/// small box that breaks the symmetry.
std::vector<Segment> room(bool box) {
  std::vector<Segment> s;
  testing::addBox(s, {0.0, 0.0}, {8.0, 6.0});
  if (box) testing::addBox(s, {5.6, 4.4}, {6.0, 4.8});
  return s;
}

/// Maps the room into `m` from known poses (scans at the truth).
void mapRoom(Mapper& m, const std::vector<Segment>& world, std::mt19937& rng) {
  double t = 0.0;
  for (double x = 1.0; x <= 7.0; x += 0.5)
    for (const double y : {1.0, 3.0, 5.0}) {
      m.processScanAt(scanAt(world, Pose2(x, y, 0.3 * x), t, rng), Pose2(x, y, 0.3 * x));
      t += 0.1;
    }
}

using testing::garbageScan;

struct KidnapRun {
  std::vector<ScanUpdate> updates;
  std::vector<Pose2> truth;
};

/// A requested relocalization (no hint) and `scans` scans from `start` on, creeping 0.1 m and
/// 0.03 rad per scan, with exact odometry.
KidnapRun kidnapped(Mapper& m, const std::vector<Segment>& world, const Pose2& start, int scans,
                    std::mt19937& rng) {
  KidnapRun run;
  EXPECT_EQ(m.requestRelocalization(), "");
  Pose2 truth = start;
  const Pose2 step(0.1, 0.0, 0.03);
  for (int k = 0; k < scans; ++k) {
    run.updates.push_back(m.processScan(scanAt(world, truth, 100.0 + 0.1 * k, rng), truth));
    run.truth.push_back(truth);
    truth = truth * step;
  }
  return run;
}

TEST(MapperHypotheses, LookAlikePlacesAreToldApartByTheNextScans) {
  const auto world = room(true);
  const Pose2 start(3.2, 2.2, 0.4);
  for (const int scans : {3, 0}) {
    MapperConfig cfg;
    cfg.relocalize_hypothesis_scans = scans;
    std::mt19937 rng(5);
    Mapper m(cfg);
    mapRoom(m, world, rng);
    const KidnapRun run = kidnapped(m, world, start, 4, rng);
    const ScanUpdate& first = run.updates.front();
    std::printf("hypothesis scans %d: first scan %s, %d hypotheses; verified", scans,
                first.relocalization_verdict, first.hypotheses);
    for (const RelocalizationCandidate& c : first.relocalization.candidates)
      std::printf(" %.3f (%.2f m)", c.verified, xyError(c.pose, run.truth.front()));
    std::printf("; after 4 scans %s, %.3f m off\n", toString(m.trackingState()),
                xyError(m.pose(), run.truth.back()));
    // A single scan cannot tell the place from its half turn ...
    ASSERT_GE(first.relocalization.candidates.size(), 2u);
    EXPECT_FALSE(first.relocalized);
    if (scans == 0) {
      // ... so without hypotheses every scan is refused on its own.
      EXPECT_EQ(std::string(first.relocalization_verdict), "refused: several places verified");
      EXPECT_NE(m.trackingState(), TrackingState::kTracking);
      continue;
    }
    // ... the next scans can: the right place, confirmed by the scans that told it apart.
    EXPECT_GE(first.hypotheses, 2);
    EXPECT_EQ(m.trackingState(), TrackingState::kTracking);
    EXPECT_LT(xyError(m.pose(), run.truth.back()), 0.05);
    EXPECT_EQ(m.counters().relocalizations, 1u);
  }
}

TEST(MapperHypotheses, AnExactlySymmetricRoomStaysWithoutAnAnswer) {
  const auto world = room(false);
  MapperConfig cfg;
  std::mt19937 rng(6);
  Mapper m(cfg);
  mapRoom(m, world, rng);
  const KidnapRun run = kidnapped(m, world, Pose2(3.2, 2.2, 0.4), 12, rng);
  int tracked = 0;
  for (const ScanUpdate& up : run.updates) {
    EXPECT_FALSE(up.relocalized);
    tracked += up.hypotheses > 0 ? 1 : 0;
  }
  EXPECT_GT(tracked, 0);  // the hypotheses were tracked, and never told apart
  EXPECT_NE(m.trackingState(), TrackingState::kTracking);
  EXPECT_EQ(m.counters().relocalizations, 0u);
}

TEST(MapperHypotheses, ARefutedAnswerToARequestIsRequestedAgain) {
  // The answer at scan 0 is refuted by scan 1 (it matches nothing); scan 2 is a half turn from
  // where the odometry says: only a search at every heading finds it, which the request is.
  auto world = room(false);  // with three boxes: no look-alike
  testing::addBox(world, {2.0, 1.5}, {2.6, 2.1});
  testing::addBox(world, {5.5, 3.5}, {6.3, 4.0});
  testing::addBox(world, {3.5, 4.3}, {4.0, 4.9});
  MapperConfig cfg;
  std::mt19937 rng(7);
  Mapper m(cfg);
  mapRoom(m, world, rng);
  ASSERT_EQ(m.requestRelocalization(), "");
  const Pose2 a(3.0, 3.0, 0.2);
  const ScanUpdate u0 = m.processScan(scanAt(world, a, 100.0, rng), a);
  ASSERT_TRUE(u0.relocalized);
  ASSERT_LT(xyError(u0.pose, a), 0.05);
  const ScanUpdate u1 = m.processScan(garbageScan(100.1), a);
  ASSERT_EQ(u1.status, ScanUpdate::Status::kRejected);
  ASSERT_EQ(m.trackingState(), TrackingState::kLost);
  const Pose2 b(5.5, 2.0, a.yaw + M_PI);
  const ScanUpdate u2 = m.processScan(scanAt(world, b, 100.2, rng), a);
  std::printf("after the refuted answer: %s, %s, %.3f m from the truth\n",
              u2.relocalization_verdict, toString(u2.tracking), xyError(u2.pose, b));
  EXPECT_TRUE(u2.relocalized);
  EXPECT_LT(xyError(u2.pose, b), 0.05);
}

}  // namespace
}  // namespace sparse_nav::core
