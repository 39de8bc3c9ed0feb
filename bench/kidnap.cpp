// Kidnapped-robot relocalization on each shared log's final map (issue 14 item 4): the log is
// mapped as `sparse_nav_offline map` maps it (front end, then the batch pass); then, for each of
// --kidnaps seeded scans k (after the first 50), a localization mapper on that map is told the
// robot may be anywhere (Mapper::requestRelocalization, no hint) and gets scans k..k+3 with
// their odometry. Outcome per kidnap, against the pose the run itself gave each scan:
//   right:   tracking again by scan k+3 and within 0.2 m / 3 deg there;
//   wrong:   tracking again but farther (a wrong relocalization accepted: must be 0);
//   refused: not tracking by scan k+3 (no answer: ambiguous, or a search without result).
// Also the search time per searched scan (median, p90, max; wall, and the thread's CPU time of
// the whole scan that searched, which a loaded machine does not inflate), its nodes, the
// map's size and the time to load the map into a localization mapper (loadSnapshot: the
// relocalizer's pyramids are built there, once per map, not per request).
// KIDNAP_DEBUG=1 prints every kidnap's searches (verdict, score, rival, nodes, ms), every scan's
// state and error, the look-alike hypotheses tracked, and the same scans tracked from the run's own
// pose (no kidnap) against the reference log (*-corrected.log.gz), to stderr.
//   build/bin/kidnap [--data ../shared/datasets] [--logs intel,aces,...] [--kidnaps 100]
//                    [--seed 1] [--scans 3] [--max-see-through S] [--free-margin M]
//                    [--ambiguity-ratio R] [--leaf-level L] [--segment-half-length H]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "log_records.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/relocalizer_check.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav {
namespace {

using Log = bench::LogRecords;
using bench::readLogRecords;

struct Outcome {
  int right = 0, wrong = 0, refused = 0;
  std::vector<double> search_ms, search_cpu_ms, nodes, load_ms;
  double worst_right_xy = 0.0;
};

/// This thread's CPU time (ms): on a shared, loaded machine the wall time includes waiting for
/// a core, this does not.
double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The view check's seen-through share of `scan` at `pose` on `mapper`'s map (diagnostics).
double seenThrough(const core::Mapper& mapper, const core::LaserScan& scan,
                   const core::Pose2& pose) {
  const std::vector<core::ScanPoints> parts = {core::scanToPoints(scan, mapper.config().scan)};
  return core::checkView(mapper.map(), pose, parts, mapper.config().relocalize_view)
      .seenThroughShare();
}

struct FinalMap {
  std::vector<core::Pose2> poses;  ///< the run's pose of every scan
  core::MapSnapshot snapshot;
};

/// The log mapped as `sparse_nav_offline map` maps it: the front end, then the batch pass.
FinalMap mapAsTheToolDoes(const Log& log) {
  const core::MapperConfig config;
  auto front = std::make_unique<core::Mapper>(config);
  core::BatchPass record;
  for (std::size_t k = 0; k < log.scans.size(); ++k)
    record.record(log.scans[k], front->processScan(log.scans[k], log.odometry[k]), log.odometry[k],
                  *front);
  const core::OdometryNoiseAlphas noise =
      front->odometryNoise().odometryOnly(config.info_floor_xy, config.info_floor_yaw);
  const core::BatchPassResult run = record.run(config, &noise);
  return {run.map->trajectory(), run.map->snapshot()};
}

/// The candidates' verified scores, best search score first ("-" when one failed).
std::string verifiedScores(const core::RelocalizationResult& r) {
  std::string s;
  char buf[32];
  for (const core::RelocalizationCandidate& c : r.candidates) {
    if (c.verified < 0.0)
      std::snprintf(buf, sizeof buf, "%s-", s.empty() ? "" : " ");
    else
      std::snprintf(buf, sizeof buf, "%s%.3f", s.empty() ? "" : " ", c.verified);
    s += buf;
  }
  return s;
}

/// Diagnostics (KIDNAP_DEBUG): the same scans k..k+follow tracked by a localization mapper
/// that starts at the run's own pose of scan k (no kidnap): how far from the run's poses the
/// map's registration of these scans lies, for comparison with the kidnap's error.
/// `a` against the reference pose `r` moved onto the run's frame at scan k-1 by `align`:
/// "dxy m / dyaw deg" (signed yaw).
std::string againstReference(const core::Pose2& a, const core::Pose2& align, const core::Pose2& r) {
  const core::Pose2 e = core::Pose2::between(align * r, a);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f m / %+.2f deg", std::hypot(e.x, e.y),
                core::normalizeAngle(e.yaw) * 180.0 / M_PI);
  return buf;
}

void traceFromTheRunsPose(const core::MapperConfig& config, const core::MapSnapshot& snapshot,
                          const Log& log, const std::vector<core::Pose2>& poses,
                          const std::vector<core::Pose2>& reference, std::size_t k, int follow,
                          const std::string& name) {
  core::Mapper m(config);
  m.loadSnapshot(snapshot);
  m.setPose(poses[k - 1], log.odometry[k - 1]);
  const bool with_reference = reference.size() == poses.size();
  const core::Pose2 align =
      with_reference ? poses[k - 1] * reference[k - 1].inverse() : core::Pose2();
  for (std::size_t j = k; j <= k + static_cast<std::size_t>(follow); ++j) {
    const core::ScanUpdate up = m.processScan(log.scans[j], log.odometry[j]);
    std::string steps;
    if (with_reference)
      steps = "; against the reference (aligned at scan k-1): the run's " +
              againstReference(poses[j], align, reference[j]) + ", this tracking's " +
              againstReference(up.pose, align, reference[j]);
    std::fprintf(stderr,
                 "kidnap: %s scan %zu+%zu: from the run's pose: %s, %.3f m / %.2f deg from the "
                 "run's (inliers %.2f, rms %.3f, search score %.3f)%s\n",
                 name.c_str(), k, j - k, core::toString(up.tracking),
                 std::hypot(up.pose.x - poses[j].x, up.pose.y - poses[j].y),
                 std::abs(core::normalizeAngle(up.pose.yaw - poses[j].yaw)) * 180.0 / M_PI,
                 up.icp.inlier_ratio, up.icp.rms_residual, up.search_score, steps.c_str());
  }
}

/// The reference log's poses (diagnostics; empty when it cannot be read).
std::vector<core::Pose2> readReference(const std::string& path) {
  std::vector<core::Pose2> out;
  try {
    auto reader = io::openLog(path);
    io::LogRecord r;
    while (reader->next(r)) out.push_back(r.logged_pose);
  } catch (const std::exception&) {
    out.clear();
  }
  return out;
}

/// Diagnostics (KIDNAP_DEBUG): scan k+(j-k) of a kidnap: its state and error against the run's
/// pose `run`, the hypotheses tracked, the search.
void printScan(const std::string& name, std::size_t k, std::size_t j, const core::ScanUpdate& up,
               const core::Pose2& run, const core::Mapper& loc, const core::LaserScan& scan) {
  std::fprintf(stderr, "kidnap: %s scan %zu+%zu: %s, %s, pose %.3f m / %.2f deg from the run's\n",
               name.c_str(), k, j - k, core::toString(up.tracking),
               up.status == core::ScanUpdate::Status::kRegistered ? "registered" : "not registered",
               std::hypot(up.pose.x - run.x, up.pose.y - run.y),
               std::abs(core::normalizeAngle(up.pose.yaw - run.yaw)) * 180.0 / M_PI);
  if (*up.hypotheses_verdict) {
    std::string h;
    for (const core::RelocalizationCandidate& c : up.tracked_hypotheses) {
      char buf[96];
      std::snprintf(buf, sizeof buf, " [%.2f m / %.1f deg: %.3f, product %.3f]",
                    std::hypot(c.pose.x - run.x, c.pose.y - run.y),
                    std::abs(core::normalizeAngle(c.pose.yaw - run.yaw)) * 180.0 / M_PI, c.verified,
                    c.score);
      h += buf;
    }
    std::fprintf(stderr, "kidnap: %s scan %zu+%zu: hypotheses: %s, %d left;%s\n", name.c_str(), k,
                 j - k, up.hypotheses_verdict, up.hypotheses, h.c_str());
  }
  if (up.relocalization_searched) {
    const core::RelocalizationResult& r = up.relocalization;
    const core::Pose2& t = run;
    std::fprintf(stderr,
                 "kidnap: %s scan %zu+%zu: %s; score %.3f, %zu candidates (2nd %.3f; "
                 "verified %s), "
                 "best %.2f m / %.1f deg from the run's pose, %ld nodes, %.1f ms; seen "
                 "through at the run's pose %.3f\n",
                 name.c_str(), k, j - k, up.relocalization_verdict, r.score, r.candidates.size(),
                 r.second_score, verifiedScores(r).c_str(),
                 std::hypot(r.pose.x - t.x, r.pose.y - t.y),
                 std::abs(core::normalizeAngle(r.pose.yaw - t.yaw)) * 180.0 / M_PI, r.nodes,
                 up.relocalization_ms, seenThrough(loc, scan, t));
  }
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  using namespace sparse_nav;
  std::string data = "../shared/datasets", logs = "intel,aces,fhw,freiburg-101,csail";
  int kidnaps = 100, seed = 1, follow = 3;
  core::MapperConfig loc_config;  // the localization mapper's; options may change it
  loc_config.localization_only = true;
  bench::forEachOption(argc, argv, "kidnap", [&](const std::string& n, const std::string& v) {
    if (n == "--data")
      data = v;
    else if (n == "--logs")
      logs = v;
    else if (n == "--kidnaps")
      kidnaps = std::stoi(v);
    else if (n == "--seed")
      seed = std::stoi(v);
    else if (n == "--scans")
      follow = std::stoi(v);
    else if (n == "--max-see-through")  // MapperConfig::relocalize_max_see_through
      loc_config.relocalize_max_see_through = std::stod(v);
    else if (n == "--free-margin")  // RelocalizerConfig::free_margin (< 0: off)
      loc_config.relocalizer.free_margin = std::stod(v);
    else if (n == "--ambiguity-ratio")  // RelocalizerConfig::ambiguity_ratio
      loc_config.relocalizer.ambiguity_ratio = std::stod(v);
    else if (n == "--leaf-level")  // RelocalizerConfig::leaf_level
      loc_config.relocalizer.leaf_level = std::stoi(v);
    else if (n == "--segment-half-length")  // NearestPointFieldConfig::segment_half_length
      loc_config.field.segment_half_length = std::stod(v);
    else
      return false;
    return true;
  });
  const bool debug = std::getenv("KIDNAP_DEBUG") != nullptr;
  std::printf(
      "| log | scans | map points | kidnaps | right (<= 0.2 m, 3 deg) | wrong accepted | refused "
      "| search ms median / p90 / max | search CPU ms median / p90 | nodes median | map load ms "
      "| worst right error m |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::stringstream names(logs);
  for (std::string name; std::getline(names, name, ',');) {
    const Log log = readLogRecords(data + "/" + name + "-odom.log.gz");
    const FinalMap final_map = mapAsTheToolDoes(log);
    const std::vector<core::Pose2>& poses = final_map.poses;
    const core::MapSnapshot& snapshot = final_map.snapshot;
    const std::vector<core::Pose2> reference =
        debug ? readReference(data + "/" + name + "-corrected.log.gz") : std::vector<core::Pose2>();

    std::mt19937 rng(static_cast<unsigned>(seed));
    std::uniform_int_distribution<std::size_t> pick(50, log.scans.size() - 1 - follow);
    Outcome o;
    for (int i = 0; i < kidnaps; ++i) {
      const std::size_t k = pick(rng);
      core::Mapper loc(loc_config);
      const auto t_load = std::chrono::steady_clock::now();
      loc.loadSnapshot(snapshot);
      o.load_ms.push_back(msSince(t_load));
      // Tracking "somewhere else" first, with this scan's odometry: the kidnap.
      loc.setPose(core::Pose2(0.0, 0.0, 0.0), log.odometry[k]);
      if (const std::string error = loc.requestRelocalization(); !error.empty()) {
        std::fprintf(stderr, "kidnap: %s: %s\n", name.c_str(), error.c_str());
        return 1;
      }
      core::ScanUpdate up;
      for (std::size_t j = k; j <= k + follow; ++j) {
        const double cpu0 = threadCpuMs();
        up = loc.processScan(log.scans[j], log.odometry[j]);
        if (up.relocalization_searched) {
          o.search_ms.push_back(up.relocalization_ms);
          o.search_cpu_ms.push_back(threadCpuMs() - cpu0);  // the whole scan, search included
          o.nodes.push_back(static_cast<double>(up.relocalization.nodes));
        }
        if (debug) printScan(name, k, j, up, poses[j], loc, log.scans[j]);
      }
      if (debug) traceFromTheRunsPose(loc_config, snapshot, log, poses, reference, k, follow, name);
      const core::Pose2& truth = poses[k + follow];
      const double xy = std::hypot(up.pose.x - truth.x, up.pose.y - truth.y);
      const double yaw = std::abs(core::normalizeAngle(up.pose.yaw - truth.yaw));
      if (loc.trackingState() != core::TrackingState::kTracking) {
        ++o.refused;
        if (debug)
          std::fprintf(stderr, "kidnap: %s scan %zu: refused (%s; %zu searches, %zu found)\n",
                       name.c_str(), k, core::toString(loc.trackingState()),
                       loc.counters().relocalization_searches, loc.counters().relocalizations);
      } else if (xy <= 0.2 && yaw <= 3.0 * M_PI / 180.0) {
        ++o.right;
        o.worst_right_xy = std::max(o.worst_right_xy, xy);
      } else {
        ++o.wrong;
        std::fprintf(stderr,
                     "kidnap: %s scan %zu: wrong, %.2f m / %.1f deg off (seen through there %.3f, "
                     "at the run's pose %.3f)\n",
                     name.c_str(), k, xy, yaw * 180.0 / M_PI,
                     seenThrough(loc, log.scans[k + follow], up.pose),
                     seenThrough(loc, log.scans[k + follow], truth));
      }
    }
    std::printf(
        "| %s | %zu | %zu | %d | %d | %d | %d | %.1f / %.1f / %.1f | %.1f / %.1f | %.0f | %.1f "
        "| %.3f |\n",
        name.c_str(), log.scans.size(), snapshot.points.size(), kidnaps, o.right, o.wrong,
        o.refused, bench::quantile(o.search_ms, 0.5), bench::quantile(o.search_ms, 0.9),
        bench::quantile(o.search_ms, 1.0), bench::quantile(o.search_cpu_ms, 0.5),
        bench::quantile(o.search_cpu_ms, 0.9), bench::quantile(o.nodes, 0.5),
        bench::quantile(o.load_ms, 0.5), o.worst_right_xy);
    std::fflush(stdout);
  }
  return 0;
}
