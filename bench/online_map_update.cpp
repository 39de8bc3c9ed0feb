// Issue 14, the online correction's map update: the Slam nodelet's online back end run over a
// log synchronously (core only, no ROS: every scan goes to the front end, the record and
// core::OnlineBackEnd, which solves after each keyframe), and at each correction the map made
// two ways from the same corrected poses:
//   full:        BatchPass::rebuild (what the nodelet does today) + adopt;
//   incremental: BatchPass::adoptInPlace on the front end's map (the scans from the first
//                moved one taken out and inserted again, Mapper::rewindTo).
// --mode says which of the two the front end tracks on afterwards (the other is made too, for
// the timing and the comparison, on a side copy: the full rebuild is cheap to redo, so in
// --mode incremental it is made from the record; in --mode full the incremental update runs
// on a rebuild of the pre-correction poses, untimed setup).
// Prints per correction: scan, scans corrected, first moved scan, scans re-inserted, ms of
// both, map points of both and how many differ (sorted (keyframe, position) rows, 1e-6 m);
// at the end the totals, and writes DIR/LOG-MODE-{final,published}.tum (the run's final poses,
// and each scan's pose as the front end had it when the scan came) for
// `sparse_nav_offline eval`.
//   build/bin/online_map_update [--data ../shared/datasets] [--logs intel,aces] [--mode
//       incremental|full] [--out DIR] [--tol-xy 0.01] [--tol-yaw 0.001] [--max-scans N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "bench_util.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/backend/online_back_end.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string data = "../shared/datasets", out = ".", mode = "incremental";
  std::vector<std::string> logs = {"intel", "aces"};
  core::MapUpdateTolerance tol;
  std::size_t max_scans = 0;
};

using Row = std::tuple<std::uint32_t, double, double>;
std::vector<Row> rows(const core::Mapper& m) {
  std::vector<Row> r;
  for (const auto& p : m.map().points()) r.emplace_back(p.keyframe, p.position.x(), p.position.y());
  std::sort(r.begin(), r.end());
  return r;
}

/// Points of `a` without a point of the same keyframe within 1e-6 m in `b` (both sorted).
std::size_t unmatched(const std::vector<Row>& a, const std::vector<Row>& b) {
  std::size_t n = 0;
  for (const Row& p : a) {
    const auto lo = std::lower_bound(b.begin(), b.end(), Row(std::get<0>(p), -1e300, -1e300));
    bool found = false;
    for (auto it = lo; it != b.end() && std::get<0>(*it) == std::get<0>(p) && !found; ++it)
      found =
          std::hypot(std::get<1>(*it) - std::get<1>(p), std::get<2>(*it) - std::get<2>(p)) < 1e-6;
    n += found ? 0 : 1;
  }
  return n;
}

/// Free-space cells whose count differs, and those whose "observed free" (> 0) differs.
std::pair<std::size_t, std::size_t> freeDiff(const core::Mapper& a, const core::Mapper& b) {
  const auto& ga = a.freeSpace().grid();
  const auto& gb = b.freeSpace().grid();
  const double res = a.freeSpace().config().resolution;
  std::size_t count = 0, observed = 0;
  for (int y = std::min(ga.minY(), gb.minY());
       y < std::max(ga.minY() + ga.height(), gb.minY() + gb.height()); ++y)
    for (int x = std::min(ga.minX(), gb.minX());
         x < std::max(ga.minX() + ga.width(), gb.minX() + gb.width()); ++x) {
      const Eigen::Vector2d c((x + 0.5) * res, (y + 0.5) * res);
      const int ca = a.freeSpace().freeCount(c), cb = b.freeSpace().freeCount(c);
      count += ca != cb ? 1 : 0;
      observed += (ca > 0) != (cb > 0) ? 1 : 0;
    }
  return {count, observed};
}

void runLog(const Options& o, const std::string& name) {
  const std::string path = o.data + "/" + name + "-odom.log.gz";
  auto reader = io::openLog(path);
  const core::MapperConfig config;
  const core::BatchLoopClosureConfig batch;
  auto front = std::make_unique<core::Mapper>(config);
  core::BatchPass record(batch);
  core::OnlineBackEnd back(batch);
  std::vector<io::StampedPose> published;
  std::vector<double> stamps;
  double full_ms = 0.0, inc_ms = 0.0, full_max = 0.0, inc_max = 0.0;
  std::size_t corrections = 0, reinserted = 0, scanned = 0;
  std::printf("%s (--mode %s, tolerance %.3f m %.4f rad)\n", name.c_str(), o.mode.c_str(), o.tol.xy,
              o.tol.yaw);
  std::printf("  %6s %6s %6s %6s %9s %9s %8s %8s %8s %9s %9s\n", "scan", "scans", "first", "moved",
              "full_ms", "incr_ms", "pts_full", "pts_incr", "differ", "free_cnt", "free_obs");
  io::LogRecord r;
  while (reader->next(r) && (o.max_scans == 0 || stamps.size() < o.max_scans)) {
    const std::optional<core::Pose2> odom =
        r.has_odometry ? std::optional<core::Pose2>(r.odometry) : std::nullopt;
    const core::ScanUpdate up = front->processScan(r.scan, odom);
    record.record(r.scan, up, odom, *front);
    published.push_back({r.scan.stamp, up.pose});
    stamps.push_back(r.scan.stamp);
    back.setOdometryNoise(
        front->odometryNoise().odometryOnly(config.info_floor_xy, config.info_floor_yaw));
    back.addScan(record.scan(record.size() - 1));
    const core::OnlineSolve solve = back.solve();
    if (!solve.correct) continue;
    const std::vector<core::Pose2> poses = back.correctedPoses(record.poses());
    ++corrections;
    scanned += poses.size();
    // Full: the rebuild of every scan, then adopt (the catch-up is empty: synchronous).
    const auto t0 = Clock::now();
    core::BatchPassResult full = record.rebuild(config, poses);
    const double f_ms = bench::msSince(t0);
    core::MapUpdateStats st;
    double i_ms = 0.0;
    std::size_t differ = 0, pts_full = full.map->map().size(), pts_inc = 0;
    std::pair<std::size_t, std::size_t> free{0, 0};
    if (o.mode == "incremental") {
      const auto t1 = Clock::now();
      if (!record.adoptInPlace(*front, poses, o.tol, &st)) {
        std::fprintf(stderr, "online_map_update: updateMap refused\n");
        std::exit(1);
      }
      i_ms = bench::msSince(t1);
      pts_inc = front->map().size();
      const auto a = rows(*full.map), b = rows(*front);
      differ = unmatched(a, b) + unmatched(b, a);
      free = freeDiff(*full.map, *front);
    } else {
      // The incremental update of the same correction on a side map at the old poses.
      core::BatchPassResult side = record.rebuild(config, record.poses());
      const auto t1 = Clock::now();
      st = record.updateMap(*side.map, poses, o.tol);
      i_ms = bench::msSince(t1);
      pts_inc = side.map->map().size();
      const auto a = rows(*full.map), b = rows(*side.map);
      differ = unmatched(a, b) + unmatched(b, a);
      free = freeDiff(*full.map, *side.map);
      record.adopt(full, *front);
      front = std::move(full.map);
    }
    back.markApplied();
    full_ms += f_ms;
    inc_ms += i_ms;
    full_max = std::max(full_max, f_ms);
    inc_max = std::max(inc_max, i_ms);
    reinserted += st.reinserted;
    std::printf("  %6zu %6zu %6zu %6zu %9.1f %9.1f %8zu %8zu %8zu %9zu %9zu\n", stamps.size() - 1,
                poses.size(), st.first, st.reinserted, f_ms, i_ms, pts_full, pts_inc, differ,
                free.first, free.second);
  }
  std::printf(
      "  %zu corrections: full %.1f ms mean %.1f max, incremental %.1f ms mean %.1f max; "
      "scans re-inserted %.1f %% of the scans corrected; final map %zu points\n",
      corrections, corrections ? full_ms / corrections : 0.0, full_max,
      corrections ? inc_ms / corrections : 0.0, inc_max,
      scanned ? 100.0 * reinserted / scanned : 0.0, front->map().size());
  // The same update for a correction that moves only the newest scans (a loop whose older end
  // is recent): the scans from share f of the run on moved by 0.1 m, 0.05 m, 0.01 rad.
  std::printf("  synthetic corrections on the final record (%zu scans):\n", record.size());
  std::printf("  %8s %6s %9s %9s %8s %8s\n", "moved_from", "moved", "full_ms", "incr_ms", "differ",
              "free_obs");
  for (const double f : {0.95, 0.9, 0.75, 0.5, 0.3}) {
    const std::vector<core::Pose2>& now = record.poses();
    const auto from = static_cast<std::size_t>(f * static_cast<double>(now.size()));
    std::vector<core::Pose2> poses = now;
    for (std::size_t k = from; k < poses.size(); ++k)
      poses[k] = now[from] * core::Pose2(0.1, 0.05, 0.01) * core::Pose2::between(now[from], now[k]);
    core::BatchPassResult side = record.rebuild(config, now);
    const auto t0 = Clock::now();
    core::BatchPassResult full = record.rebuild(config, poses);
    const double f_ms = bench::msSince(t0);
    const auto t1 = Clock::now();
    const core::MapUpdateStats st = record.updateMap(*side.map, poses, o.tol);
    const double i_ms = bench::msSince(t1);
    const auto a = rows(*full.map), b = rows(*side.map);
    std::printf("  %8zu %6zu %9.1f %9.1f %8zu %8zu%s\n", from, st.reinserted, f_ms, i_ms,
                unmatched(a, b) + unmatched(b, a), freeDiff(*full.map, *side.map).second,
                st.from_scratch ? " (from scratch)" : "");
  }
  std::vector<io::StampedPose> final_poses;
  for (std::size_t k = 0; k < record.size(); ++k)
    final_poses.push_back({stamps[k], record.poses()[k]});
  io::writeTum(o.out + "/" + name + "-" + o.mode + "-final.tum", final_poses);
  io::writeTum(o.out + "/" + name + "-" + o.mode + "-published.tum", published);
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  sparse_nav::Options o;
  sparse_nav::bench::forEachOption(
      argc, argv, "online_map_update", [&o](const std::string& n, const std::string& v) {
        if (n == "--data") {
          o.data = v;
        } else if (n == "--out") {
          o.out = v;
        } else if (n == "--mode" && (v == "incremental" || v == "full")) {
          o.mode = v;
        } else if (n == "--logs") {
          o.logs.clear();
          std::stringstream ss(v);
          for (std::string s; std::getline(ss, s, ',');) o.logs.push_back(s);
        } else if (n == "--tol-xy") {
          o.tol.xy = std::stod(v);
        } else if (n == "--tol-yaw") {
          o.tol.yaw = std::stod(v);
        } else if (n == "--max-scans") {
          o.max_scans = static_cast<std::size_t>(std::stoul(v));
        } else {
          return false;
        }
        return true;
      });
  for (const std::string& log : o.logs) sparse_nav::runLog(o, log);
  return 0;
}
