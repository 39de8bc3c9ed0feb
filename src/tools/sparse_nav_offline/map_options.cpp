// sparse_nav_offline map's command line (map_options.hpp).

#include "map_options.hpp"

#include <cstdio>

#include "args.hpp"

namespace sparse_nav::offline {

MapOptions parseMapOptions(const std::vector<std::string>& argv, bool& help) {
  const Args args(argv,
                  {{"--out", true},
                   {"--eps", true},
                   {"--odometry", true},
                   {"--init", true},
                   {"--icp", true},
                   {"--loop-closure", true},
                   {"--batch-loops", true},
                   {"--reject-back-faces", true},
                   {"--degenerate-prior", true},
                   {"--odom-alphas", true},
                   {"--adapt-odometry-noise", true},
                   {"--relocalize", true},
                   {"--forget", true},
                   {"--hold", true},
                   {"--laser-mount", true},
                   {"--scan-topic", true},
                   {"--base-frame", true},
                   {"--odom-frame", true},
                   {"--odom-topic", true},
                   {"--quiet", false}},
                  {"LOG"});
  help = args.help();
  MapOptions o;
  if (help) return o;
  o.log = args.positional()[0];
  o.out = args.required("--out");
  o.odometry = args.choice("--odometry", {"log", "none"});
  o.init = args.choice("--init", {"correlative", "none"});
  o.icp = args.choice("--icp", {"point-to-line", "point-to-point"});
  rejectLoopClosureOption(args);
  o.quiet = args.has("--quiet");
  o.config.reject_back_faces = args.choice("--reject-back-faces", {"off", "on"}) == "on";
  // The batch pass matches as the front end does (as simmap and the Slam nodelet's ~optimize).
  o.batch_config.reject_back_faces = o.config.reject_back_faces;
  o.config.degenerate_prior = args.number("--degenerate-prior", o.config.degenerate_prior);
  if (args.has("--odom-alphas")) {
    const std::string v = args.value("--odom-alphas", "");
    double a[4];
    char tail = 0;
    if (std::sscanf(v.c_str(), "%lf,%lf,%lf,%lf%c", &a[0], &a[1], &a[2], &a[3], &tail) != 4)
      throw UsageError("--odom-alphas needs four numbers A1,A2,A3,A4, got '" + v + "'");
    o.config.odom_alpha1 = a[0];
    o.config.odom_alpha2 = a[1];
    o.config.odom_alpha3 = a[2];
    o.config.odom_alpha4 = a[3];
  }
  o.config.adapt_odometry_noise = args.choice("--adapt-odometry-noise", {"on", "off"}) == "on";
  o.config.relocalize = args.choice("--relocalize", {"on", "off"}) == "on";
  o.config.forget_seen_through = args.choice("--forget", {"off", "on"}) == "on";
  o.config.hold_in_free_space = args.choice("--hold", {"off", "on"}) == "on";
  o.config.map.eps_d = args.number("--eps", o.config.map.eps_d);
  o.config.init =
      o.init == "none" ? core::MapperConfig::Init::kNone : core::MapperConfig::Init::kCorrelative;
  o.config.icp.metric = o.icp == "point-to-point" ? core::IcpConfig::Metric::kPointToPoint
                                                  : core::IcpConfig::Metric::kPointToLine;
  // A bad value is the user's mistake (exit 2), not a failed job.
  if (const std::string problem = o.config.map.validate(); !problem.empty())
    throw UsageError("--eps: " + problem);
  if (const std::string problem = o.config.validate(); !problem.empty()) throw UsageError(problem);

  o.bag = looksLikeRosbag(o.log);
  o.mount_mode = args.value("--laser-mount", "log");
  o.mount = parseLaserMount(o.mount_mode);
  if (o.bag && o.mount.mode != LaserMountOption::Mode::kLog)
    throw UsageError("--laser-mount is for logs: a bag's mounting is its tf base -> laser");
  if (o.mount.mode == LaserMountOption::Mode::kEstimate && o.odometry != "log")
    throw UsageError("--laser-mount estimate needs the odometry (--odometry log)");
  // Batch loop closure: on by default, for logs and bags alike (on a bag the Slam nodelet's
  // ~optimize at the replay's end gives the same result).
  o.batch = args.choice("--batch-loops", {"on", "off"});
  for (const char* name : {"--scan-topic", "--base-frame", "--odom-frame", "--odom-topic"}) {
    if (!args.has(name)) continue;
    if (!o.bag) throw UsageError(std::string(name) + " is for rosbag input only");
    if (args.value(name, "").empty()) throw UsageError(std::string(name) + " needs a value");
  }
  BagScanOptions& b = o.bag_options;
  b.scan_topic = args.value("--scan-topic", b.scan_topic);
  b.base_frame = args.value("--base-frame", b.base_frame);
  b.odom_frame = args.value("--odom-frame", b.odom_frame);
  b.odom_topic = args.value("--odom-topic", "");
  b.use_odometry = o.odometry == "log";
  // The LaserBridge's scan/min_range, scan/max_range (its defaults are the mapper's).
  b.projection.min_range = o.config.scan.min_range;
  b.projection.max_range = o.config.scan.max_range;
  if (b.base_frame == b.odom_frame) throw UsageError("--base-frame and --odom-frame must differ");
  return o;
}

}  // namespace sparse_nav::offline
