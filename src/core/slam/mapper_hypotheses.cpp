// The Mapper's look-alike hypotheses (issue 12, issue 14 item 4): when a relocalization search
// verifies several places that score alike (a corridor, similar rooms), the following scans
// tell them apart rather than the search refusing at once. Each hypothesis is moved by the
// scan's odometry and verified there as the search's candidates are (registration with the
// stricter test, free-space and view checks); one that fails is dropped. Each scan's refined
// score counts as that scan's likelihood of the hypothesis, and the scans' likelihoods multiply
// (as the weights of a particle filter do): the answer is the one left, or the one whose
// product of scores leads every other's by the ambiguity ratio, the bar a single scan must
// clear. In aces' corridors the right place scores 0.74-0.79 and its look-alikes 0.70-0.75 on
// every scan (ratio 0.92-0.96): no scan alone is clear, two to four together are
// (bench/RESULTS.md, session 14). See MapperConfig's relocalize_hypothesis_scans.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

bool Mapper::trackHypotheses(const std::vector<Eigen::Vector2d>& points,
                             const std::vector<ScanPoints>& parts,
                             const std::optional<Pose2>& increment, ScanUpdate& up,
                             std::vector<Eigen::Vector2d>& icp_pts, Pose2& result) {
  struct Tracked {
    ScanUpdate update;
    std::vector<Eigen::Vector2d> points;
  };
  // The verification's window: +-2 leaves of the search.
  const int leaf_level = std::min(config_.relocalizer.leaf_level, pyramid_.levels());
  const double fine_xy = 2.0 * pyramid_.resolution() * (1 << std::max(leaf_level, 0));
  std::vector<Hypothesis> alive;
  std::vector<Tracked> tracked;
  for (const Hypothesis& h : hypotheses_) {
    // Its prior: the hypothesis moved by this scan's odometry (or the last motion without).
    const Pose2 prior = h.pose * (increment ? *increment : last_delta_);
    // The window: the verification's, or one step of the motion model's when wider.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    propagateCovariance(cov, h.pose, increment);
    const SearchWindow step = windowOf(cov);
    SearchWindow window;
    window.xy = std::clamp(step.xy, fine_xy, std::max(fine_xy, config_.window_xy_max));
    window.yaw = std::clamp(step.yaw, 0.05, config_.window_yaw_max);
    Tracked t{up, {}};
    Pose2 pose;
    if (verifyAt(points, parts, prior, window, t.update, t.points, pose)) continue;
    const double score = std::max(t.update.search_score, 1e-6);
    alive.push_back({pose, h.log_score + std::log(score), h.scans + 1});
    up.tracked_hypotheses.push_back({pose, std::exp(alive.back().log_score), score});
    tracked.push_back(std::move(t));
  }
  hypotheses_.clear();
  if (alive.empty()) {
    up.hypotheses_verdict = "every hypothesis failed";
    return false;
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < alive.size(); ++i)
    if (alive[i].log_score > alive[best].log_score) best = i;
  double rival = -HUGE_VAL;  // log of the best other product
  for (std::size_t i = 0; i < alive.size(); ++i)
    if (i != best) rival = std::max(rival, alive[i].log_score);
  if (rival >= std::log(config_.relocalizer.ambiguity_ratio) + alive[best].log_score) {
    if (alive[best].scans >= config_.relocalize_hypothesis_scans) {
      up.hypotheses_verdict = "refused: still alike";
      return false;
    }
    hypotheses_ = std::move(alive);
    up.hypotheses = static_cast<int>(hypotheses_.size());
    up.hypotheses_verdict = "still alike, tracked on";
    return false;
  }
  up.hypotheses_verdict = alive.size() == 1 ? "accepted: the only one left" : "accepted: leads";
  up.icp = tracked[best].update.icp;
  up.search_score = tracked[best].update.search_score;
  icp_pts = std::move(tracked[best].points);
  result = alive[best].pose;
  pending_confirmations_ = alive[best].scans;
  ++counters_.relocalizations;
  unconfirmed_request_ = std::exchange(requested_, std::nullopt);  // answered, unconfirmed
  return true;
}

}  // namespace sparse_nav::core
