// The online back end (online_back_end.hpp): the batch pass's rules, one keyframe at a time.

#include "sparse_nav/core/slam/backend/online_back_end.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace sparse_nav::core {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

OnlineBackEnd::OnlineBackEnd(const BatchLoopClosureConfig& config)
    : config_(config), graph_([&config] {
        if (const std::string p = config.validate(); !p.empty()) throw std::invalid_argument(p);
        return config;
      }()) {}

void OnlineBackEnd::addScan(const BatchScan& scan) {
  ++stats_.scans;
  const bool key = applied_.empty() || isKeyframe(applied_.back(), scan, config_);
  if (!key) {
    keyframe_of_.push_back(static_cast<std::uint32_t>(applied_.size() - 1));
    return;
  }
  const auto t0 = Clock::now();
  // The graph's own chain of front-end poses: the motion since the last keyframe, taken in the
  // frame the front end has now, onto the chain.
  BatchScan kf = scan;
  if (!applied_.empty())
    kf.pose = graph_.front().back() * Pose2::between(applied_.back(), scan.pose);
  graph_.addKeyframe(std::move(kf));
  applied_.push_back(scan.pose);
  keyframe_scan_.push_back(keyframe_of_.size());
  keyframe_of_.push_back(static_cast<std::uint32_t>(applied_.size() - 1));
  ++stats_.keyframes;
  const std::size_t k = graph_.size() - 1;
  // Registered against its predecessors as the estimate places them now (the batch pass's
  // first sequential edges are against the front end's placement; both are the best placement
  // known when the edge is made).
  graph_.sequentialEdge(k, graph_.estimate(), stats_.counts);
  const double due = next_query_;
  graph_.findLoops(k, k + 1, next_query_, stats_.counts);
  if (next_query_ != due) {  // this keyframe searched
    searched_at_.emplace_back(k, graph_.estimate()[k]);
    const double ms = msSince(t0);
    ++stats_.loop_searches;
    stats_.loop_search_ms += ms;
    stats_.loop_search_ms_max = std::max(stats_.loop_search_ms_max, ms);
  }
}

OnlineSolve OnlineBackEnd::solve() {
  OnlineSolve s;
  s.keyframes = static_cast<int>(graph_.size());
  const std::size_t matched = static_cast<std::size_t>(stats_.counts.matched);
  if (matched == matched_at_solve_ || graph_.size() < 2) {
    s.loops = static_cast<int>(graph_.loops().size());
    return s;
  }
  const auto t0 = Clock::now();
  matched_at_solve_ = matched;
  s.solved = true;
  graph_.optimizeWithoutOutliers(stats_.counts);
  if (config_.rematch_sequential) {
    // As the batch pass's rounds: the loops moved the neighbourhoods; register again against
    // the optimum and solve once more.
    graph_.sequentialEdges(graph_.estimate(), stats_.counts);
    graph_.optimizeWithoutOutliers(stats_.counts);
  }
  loops_at_solve_ = graph_.loops().size();
  s.loops = static_cast<int>(loops_at_solve_);
  // The agreement test, and corroboration: the loops that disagree with the applied poses
  // must come from online_corroboration keyframes' searches. They survived the outlier
  // rejection together, so they agree with each other; one search's loops alone may all be
  // one look-alike place (a corridor's next niche), several searches along the way rarely are.
  const std::vector<double> chi = graph_.loopChi(applied_);
  std::vector<int> queries;
  for (std::size_t l = 0; l < chi.size(); ++l) {
    s.chi = std::max(s.chi, chi[l]);
    if (chi[l] > config_.loop_agree_chi) queries.push_back(graph_.loops()[l].to);
  }
  std::sort(queries.begin(), queries.end());
  s.corroborating = static_cast<int>(std::unique(queries.begin(), queries.end()) - queries.begin());
  s.correct = !graph_.loops().empty() && s.chi > config_.loop_agree_chi;
  if (s.correct && s.corroborating < config_.online_corroboration) {
    s.correct = false;
    s.awaiting_corroboration = true;
  }
  if (!s.correct) {
    // The applied poses stay (as the batch pass keeps the front end's when every loop agrees);
    // the estimate goes back to them so that the next keyframes continue from what the front
    // end has.
    graph_.setEstimate(applied_);
  }
  s.ms = msSince(t0);
  ++stats_.solves;
  stats_.solve_ms += s.ms;
  stats_.solve_ms_max = std::max(stats_.solve_ms_max, s.ms);
  return s;
}

std::vector<Pose2> OnlineBackEnd::correctedPoses(const std::vector<Pose2>& current) const {
  const std::size_t n = std::min(current.size(), keyframe_of_.size());
  std::vector<Pose2> out(current.begin(), current.end());
  const std::vector<Pose2>& estimate = graph_.estimate();
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t f = keyframe_of_[s];
    out[s] = estimate[f] * Pose2::between(applied_[f], current[s]);
  }
  // Scans not yet seen ride on the newest keyframe.
  if (!applied_.empty())
    for (std::size_t s = n; s < current.size(); ++s)
      out[s] = estimate.back() * Pose2::between(applied_.back(), current[s]);
  return out;
}

void OnlineBackEnd::markApplied() {
  applied_ = graph_.estimate();
  ++stats_.corrections;
  // As the batch pass's next round, for the keyframes the correction moved: a keyframe that
  // searched for loops where drift had put it searches again where it is now (pairs drift had
  // pushed apart come into reach; pairs already matched are not tried again).
  const std::vector<Pose2>& now = graph_.estimate();
  for (auto& [k, at] : searched_at_) {
    if (std::hypot(now[k].x - at.x, now[k].y - at.y) < config_.online_research_moved) continue;
    double due = graph_.travel()[k];
    graph_.findLoops(k, k + 1, due, stats_.counts);
    at = now[k];
    ++stats_.loop_researches;
  }
}

void OnlineBackEnd::rebase(const std::vector<Pose2>& poses) {
  for (std::size_t f = 0; f < keyframe_scan_.size(); ++f)
    if (keyframe_scan_[f] < poses.size()) applied_[f] = poses[keyframe_scan_[f]];
  graph_.setEstimate(applied_);
}

}  // namespace sparse_nav::core
