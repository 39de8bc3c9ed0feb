// sparse_nav_offline map3d: the 3D sparse point map (core/slam3d/mapper3d.hpp) over a folder of PCD
// scans, in name order, or over the PointCloud2 messages of a rosbag (scan_source3.hpp). The prior
// is constant velocity, or with --prior FILE.tum the increments of that trajectory (as odometry
// would give them); the absolute poses of FILE.tum never reach the mapper. Per-scan time is the
// mapper's alone: reading and decoding a PCD file is timed apart (read_ms; for a bag, reading and
// converting the message), as a live driver would hand over a decoded cloud. Besides the wall time
// per scan, stats.json has the thread's CPU time per scan (cpu_ms): on a shared machine the wall
// time includes waiting for a core, the CPU time does not.

#include <ctime>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "map_picture.hpp"
#include "output_dir.hpp"
#include "peak_rss.hpp"
#include "progress_bar.hpp"
#include "scan_source3.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam3d/mapper3d.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/io/tum.hpp"
#include "timing_summary.hpp"

namespace sparse_nav::offline {
namespace {

using Clock = std::chrono::steady_clock;

struct Map3dOptions {
  std::string dir, out, prior, stamps, topic;
  bool quiet = false;
  core::Mapper3dConfig config;
  std::string input_kind;  ///< Scan3Source::describe()
};

Map3dOptions parseOptions(const std::vector<std::string>& argv, bool& help) {
  const Args args(argv,
                  {{"--out", true},
                   {"--eps", true},
                   {"--voxel", true},
                   {"--prior", true},
                   {"--stamps", true},
                   {"--topic", true},
                   {"--min-range", true},
                   {"--max-range", true},
                   {"--max-icp-points", true},
                   {"--coarse-eps", true},
                   {"--coarse-gate", true},
                   {"--quiet", false}},
                  {"DIR"});
  help = args.help();
  Map3dOptions o;
  if (help) return o;
  o.dir = args.positional()[0];
  o.out = args.required("--out");
  o.prior = args.value("--prior", "none");
  if (o.prior.empty()) throw UsageError("--prior needs none or a TUM file");
  o.stamps = args.value("--stamps", "");
  o.topic = args.value("--topic", "");
  o.quiet = args.has("--quiet");
  core::Mapper3dConfig& c = o.config;
  c.map.eps_d = args.number("--eps", c.map.eps_d);
  c.voxel = args.number("--voxel", c.voxel);
  c.min_range = args.number("--min-range", c.min_range);
  c.max_range = args.number("--max-range", c.max_range);
  c.coarse_eps = args.number("--coarse-eps", c.coarse_eps);
  c.coarse_voxel = std::max(c.coarse_eps, c.voxel);
  c.coarse_icp.max_correspondence_distance =
      args.number("--coarse-gate", c.coarse_icp.max_correspondence_distance);
  c.coarse_icp.min_correspondence_distance =
      std::min(c.coarse_icp.min_correspondence_distance, c.coarse_icp.max_correspondence_distance);
  const double max_points = args.number("--max-icp-points", static_cast<double>(c.max_icp_points));
  if (!(max_points >= 0.0) || max_points > 1e8 ||
      max_points != static_cast<double>(static_cast<long>(max_points)))
    throw UsageError("--max-icp-points must be a whole number >= 0");
  c.max_icp_points = static_cast<std::size_t>(max_points);
  // A bad value is the user's mistake (exit 2), not a failed job.
  if (const std::string problem = c.validate(); !problem.empty()) throw UsageError(problem);
  return o;
}

/// Poses of a TUM file with at least `scans` lines (pose i belongs to scan i).
std::vector<io::StampedPose3> readPoses(const std::string& path, std::size_t scans,
                                        const char* option) {
  std::vector<io::StampedPose3> poses = io::readTum3(path);
  if (poses.size() < scans)
    throw core::InputError(std::string(option) + " " + path + " has " +
                           std::to_string(poses.size()) + " poses for " + std::to_string(scans) +
                           " scans (pose i belongs to scan i)");
  return poses;
}

/// map.png: the top view (x, y) of the map's vertical surfaces and the trajectory, through the
/// 2D picture. Floor and ceiling points (normal within 45 deg of vertical) are left out: seen
/// from above they cover the walls. Points without a normal (clutter, edges) are kept.
void writeTopView(const std::string& path, const core::SurfaceMap3& map,
                  const std::vector<Eigen::Isometry3d>& trajectory) {
  core::SparsePointMap2 flat;
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  const auto& points = map.map().points();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::abs(map.normal(static_cast<std::uint32_t>(i)).z()) > std::sqrt(0.5)) continue;
    flat.insertUnchecked(points[i].position.head<2>(), zero, zero, points[i].keyframe);
  }
  std::vector<core::Pose2> path2;
  for (const auto& t : trajectory) {
    const Eigen::Vector3d x = t.rotation().col(0);
    path2.emplace_back(t.translation().x(), t.translation().y(), std::atan2(x.y(), x.x()));
  }
  io::writePng(path, renderMapPicture(flat, core::FreeSpaceGrid(), path2));
}

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

struct Run {
  std::vector<double> scan_ms, cpu_ms, read_ms;
  std::vector<double> stamps;  ///< from the bag's headers; empty for PCD files
  std::vector<core::Scan3Result> results;
  std::size_t input_points = 0, non_finite = 0;
  double wall_s = 0.0;
};

Run runMapper(const Map3dOptions& o, Scan3Source& scans, const std::vector<io::StampedPose3>& prior,
              core::Mapper3d& mapper) {
  Run run;
  ProgressBar bar(scans.size(), !o.quiet && ProgressBar::stderrIsTerminal());
  const auto wall_start = Clock::now();
  Scan3Input scan;
  for (std::size_t i = 0;; ++i) {
    const auto read_start = Clock::now();
    if (!scans.next(scan)) break;
    run.non_finite += scan.non_finite;
    run.input_points += scan.input_points;
    if (scan.stamp) run.stamps.push_back(*scan.stamp);
    std::optional<Eigen::Isometry3d> motion;
    if (!prior.empty() && i > 0) motion = prior[i - 1].pose.inverse() * prior[i].pose;
    const auto start = Clock::now();
    const double cpu_start = threadCpuMs();
    run.results.push_back(mapper.addScan(scan.points, motion));
    run.cpu_ms.push_back(threadCpuMs() - cpu_start);
    const auto end = Clock::now();
    run.read_ms.push_back(std::chrono::duration<double, std::milli>(start - read_start).count());
    run.scan_ms.push_back(std::chrono::duration<double, std::milli>(end - start).count());
    bar.update(i + 1);
  }
  bar.finish();
  run.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return run;
}

io::Json statsJson(const Map3dOptions& o, const Run& run, const core::Mapper3d& mapper) {
  const TimingSummary t = summarizeTimes(run.scan_ms);
  const TimingSummary r = summarizeTimes(run.read_ms);
  const TimingSummary cpu = summarizeTimes(run.cpu_ms);
  io::Json s = io::Json::object();
  s["dir"] = o.dir;
  s["input"] = o.input_kind;
  s["scans"] = run.results.size();
  std::size_t registered = 0, icp_points = 0;
  for (const auto& x : run.results) {
    registered += x.registered ? 1 : 0;
    icp_points += x.icp_points;
  }
  s["registered"] = registered;
  s["map_points"] = mapper.map().size();
  s["input_points"] = run.input_points;
  s["non_finite_points"] = run.non_finite;
  s["mean_icp_points"] =
      run.results.empty() ? 0.0 : static_cast<double>(icp_points) / run.results.size();
  for (const auto& [name, v] :
       {std::pair{"per_scan_ms", t}, std::pair{"cpu_ms", cpu}, std::pair{"read_ms", r}}) {
    s[name]["median"] = v.median;
    s[name]["p90"] = v.p90;
    s[name]["p99"] = v.p99;
    s[name]["max"] = v.max;
    s[name]["mean"] = v.mean;
  }
  s["wall_s"] = run.wall_s;
  s["peak_rss_mib"] = peakRssMib();
  s["map_memory_mib"] = static_cast<double>(mapper.map().memoryBytes()) / (1024.0 * 1024.0);
  const core::Mapper3dConfig& c = mapper.config();
  const core::IcpConfig icp = c.effectiveIcp();
  s["config"]["eps_d"] = c.map.eps_d;
  s["config"]["voxel"] = c.voxel;
  s["config"]["normal_radius"] = c.map.effectiveNormalRadius();
  s["config"]["min_range"] = c.min_range;
  s["config"]["max_range"] = c.max_range;
  s["config"]["max_icp_points"] = c.max_icp_points;
  s["config"]["icp_gate_m"] = icp.max_correspondence_distance;
  s["config"]["icp_min_gate_m"] = icp.min_correspondence_distance;
  s["config"]["coarse_eps"] = c.coarse_eps;
  s["config"]["coarse_voxel"] = c.coarse_voxel;
  s["config"]["coarse_gate_m"] = c.coarse_icp.max_correspondence_distance;
  s["config"]["prior"] = o.prior;
  io::Json& per = s["per_scan"] = io::Json::array();
  for (std::size_t i = 0; i < run.results.size(); ++i) {
    const core::Scan3Result& x = run.results[i];
    io::Json e = io::Json::object();
    e["ms"] = run.scan_ms[i];
    e["cpu_ms"] = run.cpu_ms[i];
    e["registered"] = x.registered;
    e["icp_points"] = x.icp_points;
    e["added"] = x.added;
    e["iterations"] = x.iterations;
    e["coarse_iterations"] = x.coarse_iterations;
    e["search_score"] = x.search_score;
    e["starts_tried"] = x.starts_tried;
    e["stage_ms"]["subsample"] = x.subsample_ms;
    e["stage_ms"]["search"] = x.search_ms;
    e["stage_ms"]["coarse"] = x.coarse_ms;
    e["stage_ms"]["fine"] = x.fine_ms;
    e["stage_ms"]["insert"] = x.insert_ms;
    e["prior_score"] = x.prior_score;
    e["rms_m"] = x.rms_residual;
    e["inlier_ratio"] = x.inlier_ratio;
    per.push_back(e);
  }
  return s;
}

}  // namespace

int runMap3d(const std::vector<std::string>& argv) {
  bool help = false;
  Map3dOptions o = parseOptions(argv, help);
  if (help) {
    printCommandHelp("map3d");
    return 0;
  }
  const std::unique_ptr<Scan3Source> scans = openScans3(o.dir, o.topic);
  o.input_kind = scans->describe();
  const std::size_t count = scans->size();
  std::vector<io::StampedPose3> prior, stamps;
  if (o.prior != "none") prior = readPoses(o.prior, count, "--prior");
  if (!o.stamps.empty()) stamps = readPoses(o.stamps, count, "--stamps");
  makeOutputDirectory(o.out);

  core::Mapper3d mapper(o.config);
  const Run run = runMapper(o, *scans, prior, mapper);

  std::vector<io::StampedPose3> trajectory;
  const std::vector<io::StampedPose3>& stamp_source = stamps.empty() ? prior : stamps;
  for (std::size_t i = 0; i < mapper.trajectory().size(); ++i) {
    // --stamps first, then the bag's header stamps, then the --prior file's, else the scan
    // index: PCD files carry no time.
    double stamp = static_cast<double>(i);
    if (!stamps.empty())
      stamp = stamps[i].stamp;
    else if (i < run.stamps.size())
      stamp = run.stamps[i];
    else if (!stamp_source.empty())
      stamp = stamp_source[i].stamp;
    trajectory.push_back({stamp, mapper.trajectory()[i]});
  }
  io::writeTum3(o.out + "/trajectory.tum", trajectory);
  std::vector<Eigen::Vector3f> cloud;
  cloud.reserve(mapper.map().size());
  for (const auto& p : mapper.map().map().points()) cloud.emplace_back(p.position.cast<float>());
  io::writePcd(o.out + "/map.pcd", cloud);
  writeTopView(o.out + "/map.png", mapper.map(), mapper.trajectory());
  io::writeJson(o.out + "/stats.json", statsJson(o, run, mapper));

  if (!o.quiet) {
    const TimingSummary t = summarizeTimes(run.scan_ms);
    const TimingSummary cpu = summarizeTimes(run.cpu_ms);
    std::printf(
        "%s: %zu scans; map: %zu points; per scan median %.2f ms, p90 %.2f ms, p99 %.2f ms"
        " (CPU median %.2f ms, p99 %.2f ms); peak RSS %.0f MiB\n",
        o.dir.c_str(), run.results.size(), mapper.map().size(), t.median, t.p90, t.p99, cpu.median,
        cpu.p99, peakRssMib());
    std::printf("wrote %s/{trajectory.tum,map.pcd,map.png,stats.json}\n", o.out.c_str());
  }
  return 0;
}

}  // namespace sparse_nav::offline
