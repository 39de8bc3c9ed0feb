#include "sparse_nav/core/slam/slam_health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace sparse_nav::core {

namespace {

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

const char* droppedName(int i) {
  static const char* const kNames[] = {"bad clouds (frame, stamp, fields)",
                                       "clouds without odometry (tf)",
                                       "clouds before a map (localization)"};
  return kNames[i];
}

}  // namespace

const char* toString(HealthLevel level) {
  switch (level) {
    case HealthLevel::kOk:
      return "OK";
    case HealthLevel::kWarn:
      return "WARN";
    case HealthLevel::kError:
      return "ERROR";
    case HealthLevel::kStale:
      return "STALE";
  }
  return "unknown";
}

std::string SlamHealthConfig::validate() const {
  if (window < 2 || window > 100000) return "diagnostic_window must be in [2, 100000] scans";
  if (!(rejection_warn > 0.0) || rejection_warn > 1.0)
    return "diagnostic_rejection_warn must be in (0, 1]";
  if (!(stale_after > 0.0) || stale_after > 3600.0)
    return "diagnostic_stale_after must be in (0, 3600] s";
  if (!(recent > 0.0) || recent > 86400.0) return "diagnostic_recent must be in (0, 86400] s";
  return {};
}

SlamHealth::SlamHealth(const SlamHealthConfig& config) : config_(config) {}

void SlamHealth::recordScan(double now, ScanUpdate::Status status, TrackingState tracking,
                            double ms) {
  window_.push_back({now, status, ms});
  while (window_.size() > static_cast<std::size_t>(config_.window)) window_.pop_front();
  any_scan_ = true;
  last_scan_ = now;
  untracked_run_ = tracking == TrackingState::kTracking ? 0 : untracked_run_ + 1;
}

std::size_t SlamHealth::recordDropped(double now, DroppedCloud why) {
  const auto i = static_cast<std::size_t>(why);
  last_dropped_[i] = now;
  return ++dropped_[i];
}

void SlamHealth::restart() {
  window_.clear();
  untracked_run_ = 0;
}

HealthReport SlamHealth::assess(double now, const SlamHealthContext& c) {
  HealthReport r;
  std::vector<std::pair<HealthLevel, std::string>> problems;  // in rule order
  auto raise = [&](HealthLevel level, std::string what) {
    r.level = std::max(r.level, level);
    problems.emplace_back(level, std::move(what));
  };

  // Tracking state: the front end's own rule (Mapper: lost_after rejections in a row).
  if (c.tracking == TrackingState::kLost)
    raise(HealthLevel::kError,
          "lost for " + std::to_string(untracked_run_) + " scans: not mapping, relocalizing");
  else if (c.tracking == TrackingState::kRelocalizing)
    raise(HealthLevel::kWarn, "relocalized, confirming on the next scans");

  // Input: scans arriving at all.
  if (c.waiting_for_map) {
    raise(HealthLevel::kWarn, "localization without a map: call ~load_map or set ~map_file");
  } else if (!any_scan_) {
    raise(HealthLevel::kWarn, "no scan yet");
  } else if (now - last_scan_ > config_.stale_after) {
    raise(HealthLevel::kWarn, "no scan for " + format("%.1f", now - last_scan_) + " s");
  }

  // The recent scans: how many were not registered.
  std::size_t rejected = 0, too_few = 0;
  double ms_sum = 0.0, ms_max = 0.0;
  for (const Outcome& o : window_) {
    ms_sum += o.ms;
    ms_max = std::max(ms_max, o.ms);
    if (o.status == ScanUpdate::Status::kRejected) ++rejected;
    if (o.status == ScanUpdate::Status::kTooFewPoints) ++too_few;
  }
  const double n = static_cast<double>(window_.size());
  const double not_registered = n > 0 ? static_cast<double>(rejected + too_few) / n : 0.0;
  if (window_.size() >= 2 && not_registered > config_.rejection_warn) {
    std::string what = format("%.0f", 100.0 * not_registered) + " % of the last " +
                       std::to_string(window_.size()) + " scans not registered (";
    what += std::to_string(rejected) + " rejected, " + std::to_string(too_few) + " too few points)";
    raise(HealthLevel::kWarn, what);
  }
  double rate = 0.0;
  if (window_.size() >= 2) {
    const double span = window_.back().time - window_.front().time;
    if (span > 0.0) rate = (n - 1.0) / span;
  }

  // Dropped clouds and caught exceptions, while recent.
  for (int i = 0; i < 3; ++i)
    if (dropped_[i] > 0 && now - last_dropped_[i] <= config_.recent)
      raise(HealthLevel::kWarn, std::to_string(dropped_[i]) + " " + droppedName(i) + " dropped");
  if (c.callback_exceptions > exceptions_seen_) {
    exceptions_seen_ = c.callback_exceptions;
    exceptions_grew_at_ = now;
  }
  if (exceptions_seen_ > 0 && now - exceptions_grew_at_ <= config_.recent)
    raise(HealthLevel::kWarn,
          std::to_string(exceptions_seen_) + " callback exceptions caught (see the log)");

  // Summary: the problems, worst first; "tracking" (mapping / localizing) when there are none.
  std::stable_sort(problems.begin(), problems.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [level, what] : problems) r.summary += (r.summary.empty() ? "" : "; ") + what;
  if (r.summary.empty()) r.summary = c.mapping ? "tracking, mapping" : "tracking, localizing";

  r.values = {
      {"state", toString(c.tracking)},
      {"mode", c.mapping ? "mapping" : "localization"},
      {"scans", std::to_string(c.counters.scans)},
      {"registered", std::to_string(c.counters.registered)},
      {"rejected", std::to_string(c.counters.rejected)},
      {"too few points", std::to_string(c.counters.too_few_points)},
      {"scan rate (Hz)", format("%.1f", rate)},
      {"not registered, last scans (%)", format("%.1f", 100.0 * not_registered)},
      {"last scan age (s)", any_scan_ ? format("%.2f", std::max(0.0, now - last_scan_)) : "never"},
      {"lost episodes", std::to_string(c.counters.lost_episodes)},
      {"recoveries", std::to_string(c.counters.recoveries)},
      {"relocalizations", std::to_string(c.counters.relocalizations)},
      {"map points", std::to_string(c.map_points)},
      {"registration mean, last scans (ms)", format("%.2f", n > 0 ? ms_sum / n : 0.0)},
      {"registration max, last scans (ms)", format("%.2f", ms_max)},
      {"callback exceptions", std::to_string(c.callback_exceptions)},
      {"time jumps", std::to_string(c.time_jumps)},
  };
  for (int i = 0; i < 3; ++i) r.values.emplace_back(droppedName(i), std::to_string(dropped_[i]));
  return r;
}

}  // namespace sparse_nav::core
