// The Mapper's relocalization (issue 12, issue 14 item 4): the search of a lost or kidnapped
// scan (relocalizer.hpp) and the verification of its hypotheses. See MapperConfig's "Lost and
// relocalization".
#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/relocalizer_check.hpp"

namespace sparse_nav::core {

void Mapper::ensurePyramid() {
  if (pyramid_.empty())
    pyramid_ = ScorePyramid(field_.coarseScores(), config_.relocalizer.levels, freeSpace(),
                            config_.relocalizer.free_margin);
}

bool Mapper::viewConsistent(const std::vector<ScanPoints>& parts, const Pose2& pose) const {
  return checkView(map_, pose, parts, config_.relocalize_view).seenThroughShare() <=
         config_.relocalize_max_see_through;
}

namespace {
/// The verification's ICP test failed: the match was not good enough to accept, which is no
/// evidence against the place (unlike scan points in free space or map points seen through).
const char* const kIcpTestFailed = "refused: ICP test";
}  // namespace

const char* Mapper::verifyAt(const std::vector<Eigen::Vector2d>& points,
                             const std::vector<ScanPoints>& parts, const Pose2& candidate,
                             const SearchWindow& window, ScanUpdate& up,
                             std::vector<Eigen::Vector2d>& icp_pts, Pose2& result) {
  // A fine correlative search and ICP from the candidate, with a stricter test, no scan
  // points in space the map saw free, and no map points the scan sees through.
  if (!registerAt(points, candidate, window, up, icp_pts, result,
                  config_.relocalize_min_inlier_ratio,
                  std::min(config_.relocalize_max_rms, config_.max_rms_residual)))
    return kIcpTestFailed;
  if (freeSpaceConflict(icp_pts, result) > config_.relocalize_max_free_conflict)
    return "refused: scan points in free space";
  if (!viewConsistent(parts, result)) return "refused: sees through map points";
  return nullptr;
}

bool Mapper::relocalizeScan(const std::vector<Eigen::Vector2d>& points,
                            const std::vector<ScanPoints>& parts, const Pose2& prior,
                            const SearchWindow& raw, ScanUpdate& up,
                            std::vector<Eigen::Vector2d>& icp_pts, Pose2& result) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  ensurePyramid();
  hypotheses_.clear();
  const auto pts = pick(points, voxelSubsample(points, config_.search_subsample));
  // Near the dead-reckoned pose first: a window of its uncertainty, within bounds.
  RelocalizationWindow local;
  local.center = prior;
  local.xy = std::clamp(raw.xy, config_.relocalize_xy_min, config_.relocalize_xy_local_max);
  local.yaw = std::max(raw.yaw, config_.relocalize_yaw_min);
  // Every distinct hypothesis the search returned (the best, and those nearly as good) is
  // verified. The one with the best refined (fine-grid) score is the answer, unless another that
  // passed scores at least ambiguity_ratio of it: two places the scan cannot tell apart give no
  // answer rather than a wrong one. (The search's own scores are on 2^leaf_level-cell blocks;
  // the refined ones on the fine grid at the refined poses tell look-alikes apart better.)
  auto accept = [&](const RelocalizationResult& r) {
    up.relocalization = r;
    if (r.truncated) {
      up.relocalization_verdict = "truncated";
      return false;
    }
    if (r.candidates.empty()) {
      up.relocalization_verdict = "not found";
      return false;
    }
    const char* failure = "";
    ScanUpdate kept = up;
    double best = -1.0, rival = -1.0;
    SearchWindow fine;
    fine.xy = 2.0 * r.leaf_size;
    fine.yaw = 0.05;
    std::vector<Hypothesis> verified, inconclusive;
    for (RelocalizationCandidate& c : up.relocalization.candidates) {
      ScanUpdate u = up;
      std::vector<Eigen::Vector2d> p;
      Pose2 res;
      if (const char* why = verifyAt(points, parts, c.pose, fine, u, p, res)) {
        if (!*failure) failure = why;
        // Failed on the ICP test alone (on aces the right place once missed the RMS bar by
        // 2 mm while a half-turned look-alike passed): still a rival, by its refined score.
        if (why == kIcpTestFailed && u.search_score > 0.0)
          inconclusive.push_back(
              {res.isFinite() ? res : c.pose, std::log(std::max(u.search_score, 1e-6)), 0});
        continue;
      }
      c.verified = u.search_score;
      verified.push_back({res, std::log(std::max(c.verified, 1e-6)), 0});
      if (c.verified > best) {
        rival = best;
        best = c.verified;
        kept = u;
        icp_pts = std::move(p);
        result = res;
      } else {
        rival = std::max(rival, c.verified);
      }
    }
    if (best < 0.0) {
      up.relocalization_verdict = failure;
      return false;
    }
    const double bar = config_.relocalizer.ambiguity_ratio * best;
    const bool tracks = config_.relocalize_hypothesis_scans > 0;
    bool inconclusive_rival = false;
    for (const Hypothesis& h : inconclusive) inconclusive_rival |= std::exp(h.log_score) >= bar;
    if (rival >= bar || (tracks && inconclusive_rival)) {
      if (!tracks) {
        up.relocalization_verdict = "refused: several places verified";
        return false;
      }
      // Look-alikes: the next scans decide (trackHypotheses). Only those close to the best.
      hypotheses_.clear();
      for (const std::vector<Hypothesis>* set : {&verified, &inconclusive})
        for (const Hypothesis& h : *set)
          if (std::exp(h.log_score) >= bar) hypotheses_.push_back(h);
      up.relocalization_verdict = "ambiguous: several places verified, kept as hypotheses";
      return false;
    }
    up.icp = kept.icp;
    up.search_score = kept.search_score;
    up.relocalization_verdict = "accepted";
    return true;
  };
  bool ok = false;
  if (requested_ && requested_->window) {
    ok = accept(relocalize(pts, pyramid_, *requested_->window, config_.relocalizer));
  } else if (!requested_) {
    ok = accept(relocalize(pts, pyramid_, local, config_.relocalizer));
  }
  // Then the whole map at every heading (throttled: it is the expensive one; every scan of a
  // requested search without a hint). A jump across the map needs a clearer match than one
  // near the last good pose.
  if (!ok && ((requested_ && !requested_->window) ||
              (!requested_ && lost_scans_in_episode_ % config_.relocalize_global_every == 0))) {
    RelocalizerConfig global = config_.relocalizer;
    global.min_score = std::max(global.min_score, config_.relocalize_global_min_score);
    if (requested_)
      global.max_nodes = std::max(global.max_nodes, config_.relocalize_request_max_nodes);
    ok = accept(relocalize(pts, pyramid_, wholeMapWindow(pyramid_), global));
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  up.relocalization_searched = true;
  up.relocalization_ms = ms;
  ++counters_.relocalization_searches;
  if (ok) {
    ++counters_.relocalizations;
    // Answered; the confirmation is the usual one (the request holds again if it fails).
    unconfirmed_request_ = std::exchange(requested_, std::nullopt);
  }
  counters_.relocalization_ms_total += ms;
  counters_.relocalization_ms_max = std::max(counters_.relocalization_ms_max, ms);
  return ok;
}

}  // namespace sparse_nav::core
