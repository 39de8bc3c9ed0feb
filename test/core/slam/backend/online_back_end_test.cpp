#include "sparse_nav/core/slam/backend/online_back_end.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "loop_closure_world.hpp"
#include "sparse_nav/core/eval/trajectory_metrics.hpp"
#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "sparse_nav/core/slam/backend/correction_smoother.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using testing::drifted;
using testing::runOf;
using testing::twoLaps;
using Vec = Eigen::Vector2d;

/// A run fed to the back end scan by scan, as the Slam nodelet's worker does, with a front end
/// that tracks on from each correction (the scans after one are placed by it, as
/// BatchPass::adopt places them).
struct OnlineReplay {
  std::vector<Pose2> current;    ///< the front end's poses now, per scan
  std::vector<Pose2> published;  ///< each scan's pose when it came
  int corrections = 0;
  int solves = 0;
};

OnlineReplay replay(const std::vector<BatchScan>& scans, OnlineBackEnd& back) {
  OnlineReplay r;
  Pose2 frame;  // the corrections so far: front end's pose = frame * its uncorrected pose
  for (const BatchScan& raw : scans) {
    BatchScan s = raw;
    s.pose = frame * raw.pose;
    r.current.push_back(s.pose);
    r.published.push_back(s.pose);
    back.addScan(s);
    const OnlineSolve solve = back.solve();
    if (solve.solved) ++r.solves;
    if (!solve.correct) continue;
    const std::vector<Pose2> poses = back.correctedPoses(r.current);
    frame = poses.back() * r.current.back().inverse() * frame;
    r.current = poses;
    back.markApplied();
    ++r.corrections;
  }
  return r;
}

TEST(OnlineBackEnd, ClosesTheLoopsOfADriftedRunAsTheBatchPassDoes) {
  const std::vector<Pose2> truth = twoLaps();
  const std::vector<Pose2> front = drifted(truth, 0.0015);
  const std::vector<BatchScan> scans = runOf(truth, front);
  OnlineBackEnd back{BatchLoopClosureConfig()};
  const OnlineReplay r = replay(scans, back);
  ASSERT_EQ(r.current.size(), truth.size());
  const double before = computeAte(front, truth).rmse_m;
  const double batch =
      computeAte(closeLoopsBatch(scans, BatchLoopClosureConfig()).poses, truth).rmse_m;
  const double online = computeAte(r.current, truth).rmse_m;
  const double published = computeAte(r.published, truth).rmse_m;
  EXPECT_GT(before, 0.3);  // the run is broken without loops
  EXPECT_GT(r.corrections, 0);
  // The final trajectory approaches the batch pass's (MatchesTheBatchPass below: measured
  // 0.032 m against 0.014 m, the front end 0.51 m).
  EXPECT_LT(online, 0.25 * before) << "batch " << batch;
  // What was published during the run is better than the front end alone.
  EXPECT_LT(published, before) << "online " << online;
  // How far the kept loops are from the truth (the batch pass's are all within 0.1 m).
  const auto& kf = back.keyframeScans();
  double worst_loop = 0.0;
  for (const BatchLoop& l : back.graph().loops()) {
    const Pose2 t = Pose2::between(truth[kf[static_cast<std::size_t>(l.from)]],
                                   truth[kf[static_cast<std::size_t>(l.to)]]);
    worst_loop = std::max(worst_loop, std::hypot(l.measurement.x - t.x, l.measurement.y - t.y));
  }
  std::printf("[ measured ] %zu loops kept, the worst %.3f m from the truth\n",
              back.graph().loops().size(), worst_loop);
  const OnlineBackEndStats& st = back.stats();
  EXPECT_EQ(st.scans, truth.size());
  EXPECT_GT(st.loop_searches, 0u);
  EXPECT_EQ(st.corrections, static_cast<std::size_t>(r.corrections));
  std::printf(
      "[ measured ] front %.3f m, batch %.3f m, online final %.3f m, as published %.3f m; "
      "%d corrections, %zu solves (%.1f ms mean), %zu loop searches (%.2f ms mean)\n",
      before, batch, online, published, r.corrections, st.solves,
      st.solves ? st.solve_ms / static_cast<double>(st.solves) : 0.0, st.loop_searches,
      st.loop_searches ? st.loop_search_ms / static_cast<double>(st.loop_searches) : 0.0);
}

// The incremental result as good as the batch pass's (within 0.03 m). It failed (0.059 m against
// 0.014 m) until a correction made the keyframes it moved search for loops again
// (online_research_moved, as the batch pass's next round): 0.032 m. Without that search
// 0.077 m, with online_research_moved 0.5 m 0.074 m: this test fails.
TEST(OnlineBackEnd, MatchesTheBatchPass) {
  const std::vector<Pose2> truth = twoLaps();
  const std::vector<BatchScan> scans = runOf(truth, drifted(truth, 0.0015));
  OnlineBackEnd back{BatchLoopClosureConfig()};
  const OnlineReplay r = replay(scans, back);
  const double batch =
      computeAte(closeLoopsBatch(scans, BatchLoopClosureConfig()).poses, truth).rmse_m;
  EXPECT_LT(computeAte(r.current, truth).rmse_m, batch + 0.03);
}

// As the batch pass: loops that agree with the front end's poses change nothing.
TEST(OnlineBackEnd, LoopsThatAgreeKeepThePoses) {
  const std::vector<Pose2> truth = twoLaps();
  const std::vector<BatchScan> scans = runOf(truth, truth);
  OnlineBackEnd back{BatchLoopClosureConfig()};
  const OnlineReplay r = replay(scans, back);
  EXPECT_GT(r.solves, 0);  // loops were found and solved ...
  EXPECT_GT(back.graph().loops().size(), 5u);
  EXPECT_EQ(r.corrections, 0);  // ... and agreed
  for (std::size_t k = 0; k < truth.size(); ++k) {
    ASSERT_DOUBLE_EQ(r.current[k].x, truth[k].x) << k;
    ASSERT_DOUBLE_EQ(r.current[k].yaw, truth[k].yaw) << k;
  }
}

/// A 40 m corridor 2.4 m wide with the same niche every 4 m on both sides: self-similar along
/// its length except near its ends.
std::vector<testing::Segment> niceCorridor() {
  std::vector<testing::Segment> s;
  testing::addBox(s, {0.0, 0.0}, {40.0, 2.4});
  for (double x = 3.0; x < 38.0; x += 4.0) {
    testing::addBox(s, {x, -0.4}, {x + 0.8, 0.0});
    testing::addBox(s, {x, 2.4}, {x + 0.8, 2.8});
  }
  return s;
}

// Down the corridor and back twice with a 4 % scale error (the odometry's along a featureless
// corridor): the back end must not accept a loop one niche off. Without corroboration
// (online_corroboration 1) it kept 3 wrong loops of 13 and ended at 1.84 m ATE (front end
// 0.45 m): one keyframe at a time, the first loops were decided before the later ones could
// outvote them (the batch pass on the same run keeps 59 loops, none wrong, 0.62 m). With a
// correction waiting for loops from 3 keyframes' searches: 0 wrong of 17, ATE 0.448 m.
struct CorridorOutcome {
  int wrong = 0;  ///< loops kept more than 0.2 m from the truth
  std::size_t kept = 0;
  double ate_front = 0.0, ate_online = 0.0;
};

CorridorOutcome runCorridor(const BatchLoopClosureConfig& config, bool with_batch) {
  const std::vector<testing::Segment> world = niceCorridor();
  std::vector<Pose2> truth;
  for (int leg = 0; leg < 4; ++leg) {
    const bool out = leg % 2 == 0;
    for (int k = 0; k <= 90; ++k)
      truth.push_back({out ? 1.5 + 0.4 * k : 37.5 - 0.4 * k, 1.2, out ? 0.0 : M_PI});
    for (int q = 1; q < 8; ++q)  // the turn on the spot
      truth.push_back({out ? 37.5 : 1.5, 1.2, (out ? 0.0 : M_PI) + q * M_PI / 8.0});
  }
  std::vector<Pose2> front{truth.front()};
  for (std::size_t k = 1; k < truth.size(); ++k) {
    Pose2 inc = Pose2::between(truth[k - 1], truth[k]);
    inc.x *= 1.04;
    front.push_back(front.back() * inc);
  }
  std::mt19937 rng(11);
  std::vector<BatchScan> scans;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    BatchScan s = testing::batchScanAt(world, truth[k], rng);
    s.pose = front[k];
    s.odometry = front[k];
    scans.push_back(std::move(s));
  }
  OnlineBackEnd back{config};
  const OnlineReplay r = replay(scans, back);
  CorridorOutcome out;
  const auto& kf = back.keyframeScans();
  for (const BatchLoop& l : back.graph().loops()) {
    const Pose2 t = Pose2::between(truth[kf[static_cast<std::size_t>(l.from)]],
                                   truth[kf[static_cast<std::size_t>(l.to)]]);
    if (std::hypot(l.measurement.x - t.x, l.measurement.y - t.y) > 0.2) ++out.wrong;
  }
  out.kept = back.graph().loops().size();
  out.ate_front = computeAte(front, truth).rmse_m;
  out.ate_online = computeAte(r.current, truth).rmse_m;
  std::printf(
      "[ measured ] corridor (online_corroboration %d): %zu loops kept of %d matched, %d "
      "wrong, %d candidates; ATE front %.3f m, online %.3f m\n",
      config.online_corroboration, out.kept, back.stats().counts.matched, out.wrong,
      back.stats().counts.candidates, out.ate_front, out.ate_online);
  if (with_batch) {  // the batch pass on the same run, for comparison (the same rules at once)
    const BatchLoopClosureResult batch = closeLoopsBatch(scans, config);
    int batch_wrong = 0;
    for (const BatchLoop& l : batch.loops) {
      const Pose2 t = Pose2::between(truth[static_cast<std::size_t>(l.from)],
                                     truth[static_cast<std::size_t>(l.to)]);
      if (std::hypot(l.measurement.x - t.x, l.measurement.y - t.y) > 0.2) ++batch_wrong;
    }
    std::printf("[ measured ] corridor, batch pass: %d loops kept, %d wrong, ATE %.3f m\n",
                batch.kept, batch_wrong, computeAte(batch.poses, truth).rmse_m);
  }
  return out;
}

TEST(OnlineBackEnd, NoWrongLoopsInASelfSimilarCorridor) {
  const CorridorOutcome c = runCorridor(BatchLoopClosureConfig(), true);
  EXPECT_EQ(c.wrong, 0) << c.kept << " loops kept";
  // Whatever it kept, the run is no worse for it.
  EXPECT_LE(c.ate_online, c.ate_front + 0.02);
}

// The same corridor with the first disagreeing loop correcting at once: wrong loops kept and a
// run worse than the front end (why the corroboration exists; if this passes without it, the
// corridor test above no longer tests it).
TEST(OnlineBackEnd, WithoutCorroborationTheCorridorMisleadsIt) {
  BatchLoopClosureConfig config;
  config.online_corroboration = 1;
  const CorridorOutcome c = runCorridor(config, false);
  EXPECT_GT(c.wrong, 0);
  EXPECT_GT(c.ate_online, c.ate_front + 0.2);
}

TEST(OnlineBackEnd, ScansBetweenKeyframesRideOnTheirKeyframe) {
  OnlineBackEnd back{BatchLoopClosureConfig()};
  BatchScan s;
  for (int k = 0; k < 10; ++k) {
    s.pose = {0.11 * k, 0.0, 0.0};
    back.addScan(s);
  }
  // keyframe_distance 0.3 m: scans 0, 3 (0.33 m), 6, 9.
  EXPECT_EQ(back.keyframeScans(), (std::vector<std::size_t>{0, 3, 6, 9}));
  EXPECT_FALSE(back.solve().solved);  // no loop, nothing to solve
  std::vector<Pose2> current;
  for (int k = 0; k < 11; ++k) current.push_back({0.11 * k, 0.0, 0.0});
  const std::vector<Pose2> out = back.correctedPoses(current);
  ASSERT_EQ(out.size(), current.size());
  for (std::size_t k = 0; k < out.size(); ++k) EXPECT_NEAR(out[k].x, current[k].x, 1e-12);
}

TEST(OnlineBackEnd, InvalidConfigThrows) {
  BatchLoopClosureConfig c;
  c.rounds = 0;
  EXPECT_THROW(OnlineBackEnd{c}, std::invalid_argument);
}

TEST(CorrectionSmoother, SpreadsAJumpOverStepsAndEndsOnTheEstimate) {
  CorrectionSmoother smooth(0.05, 0.02);
  const Pose2 base(2.0, 1.0, 0.3);
  EXPECT_FALSE(smooth.pending());
  EXPECT_DOUBLE_EQ(smooth.publish(base).x, base.x);  // nothing pending: the estimate
  const Pose2 correction(0.4, -0.2, 0.05);
  smooth.correct(correction, base);
  const Pose2 corrected = correction * base;
  Pose2 shown = smooth.publish(corrected);
  // The first publish after the jump is one step from what was shown before it.
  EXPECT_LE(std::hypot(shown.x - base.x, shown.y - base.y), 0.05 + 1e-9);
  EXPECT_LE(std::abs(normalizeAngle(shown.yaw - base.yaw)), 0.02 + 1e-9);
  int publishes = 1;
  while (smooth.pending() && publishes < 100) {
    const Pose2 next = smooth.publish(corrected);
    EXPECT_LE(std::hypot(next.x - shown.x, next.y - shown.y), 0.05 + 1e-9);
    EXPECT_LE(std::abs(normalizeAngle(next.yaw - shown.yaw)), 0.02 + 1e-9);
    shown = next;
    ++publishes;
  }
  EXPECT_FALSE(smooth.pending());
  EXPECT_GT(publishes, 5);  // 0.45 m at 0.05 m a step
  EXPECT_NEAR(shown.x, corrected.x, 1e-12);
  EXPECT_NEAR(shown.y, corrected.y, 1e-12);
  EXPECT_THROW(CorrectionSmoother(0.0, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace sparse_nav::core
