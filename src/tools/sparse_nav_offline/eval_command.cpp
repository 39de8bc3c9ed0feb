// sparse_nav_offline eval: ATE and RPE (docs/BENCHMARKS.md) of a TUM trajectory against the
// pose fields of a log, or against another TUM trajectory (a REFERENCE ending in ".tum"). Matching
// is by order: the map command writes exactly one line per scan, so pose i belongs to scan i; a
// count mismatch means the files do not belong together.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/eval/trajectory_metrics.hpp"
#include "sparse_nav/core/eval/trajectory_metrics3.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav::offline {
namespace {

constexpr std::size_t kRpeOffsets[] = {1, 10, 50};

struct Reference {
  std::vector<core::Pose2> poses;
  std::vector<double> stamps;
};

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Reference readReference(const std::string& path) {
  if (endsWith(path, ".tum")) {
    // Another trajectory as the reference, e.g. the nodelet pipeline's against this tool's on
    // the same bag.
    Reference ref;
    for (const io::StampedPose& p : io::readTum(path)) {
      ref.poses.push_back(p.pose);
      ref.stamps.push_back(p.stamp);
    }
    if (ref.poses.empty()) throw core::InputError(path + ": no poses");
    return ref;
  }
  auto reader = io::openLog(path);
  Reference ref;
  io::LogRecord record;
  while (reader->next(record)) {
    if (!record.has_logged_pose)
      throw core::InputError(path + ":" + std::to_string(record.line) +
                             ": scan without a pose field; not a reference log");
    ref.poses.push_back(record.logged_pose);
    ref.stamps.push_back(record.scan.stamp);
  }
  if (ref.poses.empty()) throw core::InputError(path + ": the log holds no scans");
  return ref;
}

/// "n/a" for the NaN of an RPE without pairs.
std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  return text;
}

/// eval --se3: both files TUM, scored as 6-DoF trajectories (ATE after SE(3) alignment).
int runEvalSe3(const std::string& ref_path, const std::string& tum, const Args& args) {
  if (!endsWith(ref_path, ".tum"))
    throw core::InputError("--se3 needs a TUM reference (REFERENCE ending in .tum), got " +
                           ref_path);
  const std::vector<io::StampedPose3> ref = io::readTum3(ref_path);
  const std::vector<io::StampedPose3> est = io::readTum3(tum);
  if (ref.empty()) throw core::InputError(ref_path + ": no poses");
  if (est.size() != ref.size())
    throw core::InputError(tum + " has " + std::to_string(est.size()) + " poses but " + ref_path +
                           " has " + std::to_string(ref.size()) + " (poses are matched by order)");
  std::vector<Eigen::Isometry3d> e, r;
  std::size_t stamp_mismatches = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    e.push_back(est[i].pose);
    r.push_back(ref[i].pose);
    if (std::abs(est[i].stamp - ref[i].stamp) > 1e-3) ++stamp_mismatches;
  }
  if (stamp_mismatches > 0)
    std::fprintf(stderr, "%s: warning: %zu of %zu stamps differ from the reference's by > 1 ms\n",
                 kProgram, stamp_mismatches, est.size());
  const core::Ate3Result ate = core::computeAte3(e, r);
  std::vector<core::Rpe3Result> rpe;
  for (const std::size_t k : kRpeOffsets) rpe.push_back(core::computeRpe3(e, r, k));

  std::printf("%s vs %s: %zu poses (6-DoF)\n", tum.c_str(), ref_path.c_str(), e.size());
  std::printf("ATE  rmse %s m  mean %s m  max %s m  (SE(3) alignment)\n",
              fixed(ate.rmse_m, 4).c_str(), fixed(ate.mean_m, 4).c_str(),
              fixed(ate.max_m, 4).c_str());
  std::printf("RPE  %5s  %6s  %9s  %9s\n", "k", "pairs", "trans m", "rot deg");
  for (const auto& x : rpe)
    std::printf("     %5zu  %6zu  %9s  %9s\n", x.k, x.pairs, fixed(x.mean_trans_m, 4).c_str(),
                fixed(x.mean_rot_deg, 3).c_str());
  if (args.has("--json")) {
    io::Json j = io::Json::object();
    j["reference"] = ref_path;
    j["trajectory"] = tum;
    j["scans"] = e.size();
    j["dof"] = 6;
    j["ate_rmse_m"] = ate.rmse_m;
    j["ate_mean_m"] = ate.mean_m;
    j["ate_max_m"] = ate.max_m;
    for (const auto& x : rpe) {
      io::Json& o = j["rpe"][std::to_string(x.k)];
      o["trans_m"] = x.mean_trans_m;
      o["rot_deg"] = x.mean_rot_deg;
      o["pairs"] = x.pairs;
    }
    io::writeJson(args.required("--json"), j);
  }
  return 0;
}

}  // namespace

int runEval(const std::vector<std::string>& argv) {
  const Args args(argv, {{"--json", true}, {"--se3", false}}, {"REFERENCE", "TRAJ.tum"});
  if (args.help()) {
    printCommandHelp("eval");
    return 0;
  }
  const std::string& log = args.positional()[0];
  const std::string& tum = args.positional()[1];
  if (args.has("--se3")) return runEvalSe3(log, tum, args);
  const Reference ref = readReference(log);
  const std::vector<io::StampedPose> stamped = io::readTum(tum);
  if (stamped.size() != ref.poses.size())
    throw core::InputError(tum + " has " + std::to_string(stamped.size()) + " poses but " + log +
                           " has " + std::to_string(ref.poses.size()) +
                           " scans (poses are matched to scans by order)");
  std::vector<core::Pose2> estimate;
  estimate.reserve(stamped.size());
  std::size_t stamp_mismatches = 0;
  for (std::size_t i = 0; i < stamped.size(); ++i) {
    estimate.push_back(stamped[i].pose);
    if (std::abs(stamped[i].stamp - ref.stamps[i]) > 1e-3) ++stamp_mismatches;
  }
  // Not fatal (a trajectory from another tool may use other stamps), but worth a look.
  if (stamp_mismatches > 0)
    std::fprintf(stderr, "%s: warning: %zu of %zu stamps differ from the log's by > 1 ms\n",
                 kProgram, stamp_mismatches, stamped.size());

  const core::AteResult ate = core::computeAte(estimate, ref.poses);
  std::vector<core::RpeResult> rpe;
  for (const std::size_t k : kRpeOffsets) rpe.push_back(core::computeRpe(estimate, ref.poses, k));

  std::printf("%s vs %s: %zu poses\n", tum.c_str(), log.c_str(), estimate.size());
  std::printf("ATE  rmse %s m  mean %s m  max %s m\n", fixed(ate.rmse_m, 4).c_str(),
              fixed(ate.mean_m, 4).c_str(), fixed(ate.max_m, 4).c_str());
  std::printf("RPE  %5s  %6s  %9s  %9s\n", "k", "pairs", "trans m", "rot deg");
  for (const auto& r : rpe)
    std::printf("     %5zu  %6zu  %9s  %9s\n", r.k, r.pairs, fixed(r.mean_trans_m, 4).c_str(),
                fixed(r.mean_rot_deg, 3).c_str());

  if (args.has("--json")) {
    io::Json j = io::Json::object();
    j["reference"] = log;
    j["trajectory"] = tum;
    j["scans"] = estimate.size();
    j["ate_rmse_m"] = ate.rmse_m;
    j["ate_mean_m"] = ate.mean_m;
    j["ate_max_m"] = ate.max_m;
    for (const auto& r : rpe) {
      io::Json& e = j["rpe"][std::to_string(r.k)];
      e["trans_m"] = r.mean_trans_m;  // NaN (no pairs) is written as null
      e["rot_deg"] = r.mean_rot_deg;
      e["pairs"] = r.pairs;
    }
    io::writeJson(args.required("--json"), j);
  }
  return 0;
}

}  // namespace sparse_nav::offline
