// sparse_nav_offline simmap: maps a simulated world without ROS. The robot of the simulator core
// (differential drive, noisy 360-beam laser, drifting odometry) drives a scripted tour: each
// leg is planned by the Voronoi planner on the true world and driven by the two-stage
// controller; every scan goes through the same Mapper as the Slam nodelet, reading only the
// noisy odometry. The result is the map file the stack would have built on that drive, e.g. for
// localization in sim.launch (map:=...) and the closed-loop benchmark.

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "output_dir.hpp"
#include "simmap_phantoms.hpp"
#include "simmap_tour.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/control/navigation_executor.hpp"
#include "sparse_nav/core/eval/map_vs_world.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"
#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"
#include "sparse_nav/core/sim/walking_people.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/occupancy_render.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/io/map_server_map.hpp"
#include "sparse_nav/io/places.hpp"
#include "sparse_nav/io/planner_map.hpp"
#include "sparse_nav/io/sim_world.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav::offline {

namespace {

/// A coverage waypoint sees cells this close (m): within the laser's 10 m and the free-space
/// grid's 12 m rays, with room for the walls' angle of view.
constexpr double kCoverageReach = 6.0;

core::Pose2 parsePose(const std::string& option, const std::string& text) {
  double v[3] = {0.0, 0.0, 0.0};
  int n = 0;
  std::size_t pos = 0;
  while (n < 3 && pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string part =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    try {
      std::size_t used = 0;
      v[n] = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw UsageError(option + " '" + text + "': expected x,y,yaw (m, m, rad)");
    }
    ++n;
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (n != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw UsageError(option + " '" + text + "': expected x,y,yaw (m, m, rad)");
  return {v[0], v[1], v[2]};
}

/// Waypoints in tour order: nearest first from the start, greedily.
std::vector<core::Pose2> orderGreedily(std::vector<core::Pose2> points, core::Pose2 from) {
  std::vector<core::Pose2> tour;
  while (!points.empty()) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < points.size(); ++i)
      if ((points[i].translation() - from.translation()).norm() <
          (points[best].translation() - from.translation()).norm())
        best = i;
    from = points[best];
    tour.push_back(from);
    points.erase(points.begin() + static_cast<long>(best));
  }
  return tour;
}

/// The bounding box of the planner's sites: {x0, y0, x1, y1}.
std::array<double, 4> siteBounds(const core::VoronoiPlanner& planner) {
  std::array<double, 4> b = {1e300, 1e300, -1e300, -1e300};
  for (const auto& s : planner.sites()) {
    b[0] = std::min(b[0], s.x());
    b[1] = std::min(b[1], s.y());
    b[2] = std::max(b[2], s.x());
    b[3] = std::max(b[3], s.y());
  }
  return b;
}

/// `count` random poses in free space at least `clearance` from the walls (seeded).
std::vector<core::Pose2> randomWaypoints(const core::VoronoiPlanner& planner,
                                         const core::FreeMask& free, int count, double clearance,
                                         std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto [x0, y0, x1, y1] = siteBounds(planner);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1), uyaw(-M_PI, M_PI);
  std::vector<core::Pose2> out;
  for (int tries = 0; tries < 100000 && static_cast<int>(out.size()) < count; ++tries) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (free.isFree(p) && planner.clearanceAt(p) >= clearance)
      out.emplace_back(p.x(), p.y(), uyaw(rng));
  }
  return out;
}

/// Waypoints that together see all of the world's free space: the free cells of a
/// `target_cell` grid (at least 0.4 m from the walls, where goals are drawn) are to be covered,
/// a cell counts as seen from a waypoint when it is within `reach` (m) and the straight line to
/// it keeps 5 cm from every wall point; candidates are the 1 m grid's cells the robot may stop
/// at (clearance >= `clearance`), picked greedily by how many unseen cells each adds (set
/// cover), until nothing is left to add.
std::vector<core::Pose2> coverageWaypoints(const core::VoronoiPlanner& planner,
                                           const core::FreeMask& free, double clearance,
                                           double reach, double target_cell) {
  constexpr double kCell = 1.0;
  const auto [x0, y0, x1, y1] = siteBounds(planner);
  std::vector<Eigen::Vector2d> targets, candidates;
  for (double y = y0 + 0.5 * target_cell; y < y1; y += target_cell)
    for (double x = x0 + 0.5 * target_cell; x < x1; x += target_cell) {
      const Eigen::Vector2d p(x, y);
      if (free.isFree(p) && planner.clearanceAt(p) >= 0.4) targets.push_back(p);
    }
  for (double y = y0 + 0.5 * kCell; y < y1; y += kCell)
    for (double x = x0 + 0.5 * kCell; x < x1; x += kCell) {
      const Eigen::Vector2d p(x, y);
      if (free.isFree(p) && planner.clearanceAt(p) >= clearance) candidates.push_back(p);
    }
  std::vector<std::vector<int>> sees(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i)
    for (std::size_t k = 0; k < targets.size(); ++k)
      if ((targets[k] - candidates[i]).norm() <= reach &&
          planner.segmentClearance(candidates[i], targets[k]) >= 0.05)
        sees[i].push_back(static_cast<int>(k));
  std::vector<char> seen(targets.size(), 0);
  std::vector<core::Pose2> out;
  for (;;) {
    std::size_t best = 0;
    int best_gain = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      int gain = 0;
      for (int k : sees[i]) gain += !seen[k];
      if (gain > best_gain) {
        best_gain = gain;
        best = i;
      }
    }
    if (best_gain == 0) break;
    for (int k : sees[best]) seen[k] = 1;
    out.emplace_back(candidates[best].x(), candidates[best].y(), 0.0);
  }
  return out;
}

/// Tour order by planned path length: from where the robot is, the waypoint nearest along the
/// planner's path next (unreachable ones last, in Euclidean order).
std::vector<core::Pose2> orderByPath(std::vector<core::Pose2> points, core::Pose2 from,
                                     const core::VoronoiPlanner& planner) {
  std::vector<core::Pose2> tour;
  while (!points.empty()) {
    std::size_t best = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const core::PlanResult r = planner.plan(from.translation(), points[i].translation());
      const double cost =
          r.ok() ? r.length : 1e6 + (points[i].translation() - from.translation()).norm();
      if (cost < best_cost) {
        best_cost = cost;
        best = i;
      }
    }
    from = points[best];
    tour.push_back(from);
    points.erase(points.begin() + static_cast<long>(best));
  }
  return tour;
}

/// The free point `step` metres from `here` (16 directions) furthest from the walls: where a
/// robot that ended a leg against a wall backs off to.

/// The batch pass's kept loops against the simulator's truth (scan indices = truth indices).
struct LoopTruthCheck {
  int off_truth = 0;       ///< loops > 0.1 m or 2 deg from the true relative pose
  double worst_xy = 0.0;   ///< m
  double worst_yaw = 0.0;  ///< rad
};
LoopTruthCheck checkLoopsAgainstTruth(const std::vector<core::BatchLoop>& loops,
                                      const std::vector<io::StampedPose>& truth) {
  LoopTruthCheck c;
  for (const core::BatchLoop& l : loops) {
    const core::Pose2 rel = core::Pose2::between(truth[static_cast<std::size_t>(l.from)].pose,
                                                 truth[static_cast<std::size_t>(l.to)].pose);
    const double xy = (l.measurement.translation() - rel.translation()).norm();
    const double yaw = std::abs(core::normalizeAngle(l.measurement.yaw - rel.yaw));
    c.worst_xy = std::max(c.worst_xy, xy);
    c.worst_yaw = std::max(c.worst_yaw, yaw);
    c.off_truth += xy > 0.1 || yaw > 0.035;
  }
  return c;
}

/// The tour's waypoints from `start`: a places file (--tour) in greedy order, the coverage
/// waypoints in path order, or random ones; then back to the start (close the loop).
std::vector<core::Pose2> tourWaypoints(const Args& args, const core::VoronoiPlanner& planner,
                                       const core::FreeMask& free, const core::Pose2& start,
                                       double radius, std::uint64_t seed) {
  const int waypoint_count = static_cast<int>(args.number("--waypoints", 25.0));
  const std::string tour_mode = args.choice("--tour-mode", {"coverage", "random"});
  const double reach = args.number("--coverage-reach", kCoverageReach);
  const double target_cell = args.number("--coverage-cell", 1.0);
  if (!(target_cell >= 0.1)) throw UsageError("--coverage-cell must be >= 0.1");
  if (!(reach > 0.0)) throw UsageError("--coverage-reach must be > 0");
  if (waypoint_count < 1 && !args.has("--tour")) throw UsageError("--waypoints must be >= 1");
  std::vector<core::Pose2> waypoints;
  if (args.has("--tour")) {
    for (const auto& [name, pose] : io::readPlaces(args.value("--tour", "")))
      waypoints.push_back(pose);
    waypoints = orderGreedily(waypoints, start);
  } else if (tour_mode == "coverage") {
    waypoints = orderByPath(coverageWaypoints(planner, free, radius + 0.2, reach, target_cell),
                            start, planner);
  } else {
    waypoints =
        orderGreedily(randomWaypoints(planner, free, waypoint_count, radius + 0.2, seed), start);
  }
  waypoints.push_back(start);  // close the loop: back to where the map began
  return waypoints;
}

/// The tour's mapper, people and batch settings from the options; bad values are the user's
/// mistake (exit 2), not a failed job.
TourConfig tourConfig(const Args& args, double radius, std::uint64_t seed) {
  TourConfig c;
  c.robot_radius = radius;
  c.seed = seed;
  c.quiet = args.has("--quiet");
  c.people.count = static_cast<int>(args.number("--people", 0.0));
  c.people.seed = static_cast<std::uint64_t>(args.number("--people-seed", 1.0));
  if (const std::string e = c.people.validate(); !e.empty())
    throw UsageError(e.rfind("count", 0) == 0 ? "--people" + e.substr(5) : "--people: " + e);
  core::MapperConfig& m = c.mapper;
  m.map.eps_d = args.number("--eps", m.map.eps_d);
  rejectLoopClosureOption(args);
  // The simulated worlds' walls are thinner than eps_d, as in sim.launch.
  m.reject_back_faces = args.choice("--reject-back-faces", {"on", "off"}) == "on";
  m.degenerate_prior = args.number("--degenerate-prior", 0.4);
  // The map forgetting what the laser sees through (people): off by default, as it costs the
  // maze's tour (bench/RESULTS.md).
  m.forget_seen_through = args.choice("--forget", {"off", "on"}) == "on";
  m.hold_in_free_space = args.choice("--hold", {"off", "on"}) == "on";
  if (const std::string problem = m.validate(); !problem.empty()) throw UsageError(problem);
  // Batch loop closure after the tour, as `map` does.
  c.batch = args.choice("--batch-loops", {"on", "off"}) == "on";
  c.batch_config.reject_back_faces = m.reject_back_faces;
  return c;
}

struct TrajectoryError {
  double rmse = 0.0, worst = 0.0;
};
TrajectoryError errorStats(const std::vector<double>& errors) {
  TrajectoryError e;
  double sq = 0.0;
  for (double x : errors) {
    sq += x * x;
    e.worst = std::max(e.worst, x);
  }
  e.rmse = errors.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(errors.size()));
  return e;
}

/// Writes OUT/map (+ map.pgm/.yaml), trajectory.tum (the final trajectory), ground_truth.tum,
/// online.tum and simmap.json; prints the summary line. Returns the exit code.
int writeSimMapOutputs(const std::string& out, const std::string& world_path,
                       const core::sim::OccupancyWorld& world, const core::Pose2& start,
                       std::size_t legs, const TourLegs& result, const TourRobot& robot,
                       const core::BatchPassResult& corrected, double wall_s,
                       const TourConfig& config) {
  const core::Mapper& final_map = robot.finalMap(corrected);
  const auto& truth_poses = robot.truthPoses();
  io::saveMap(out + "/map", final_map.snapshot());
  // The final trajectory (loop closures revise past poses) beside the truth, for `eval`.
  std::vector<io::StampedPose> estimate = truth_poses;
  double final_sq = 0.0, final_worst = 0.0;
  const auto& trajectory = final_map.trajectory();
  for (std::size_t i = 0; i < estimate.size() && i < trajectory.size(); ++i) {
    estimate[i].pose = trajectory[i];
    const double e = (trajectory[i].translation() - truth_poses[i].pose.translation()).norm();
    final_sq += e * e;
    final_worst = std::max(final_worst, e);
  }
  TrajectoryError final_error;
  final_error.worst = final_worst;
  final_error.rmse =
      estimate.empty() ? 0.0 : std::sqrt(final_sq / static_cast<double>(estimate.size()));
  io::writeTum(out + "/trajectory.tum", estimate);
  io::writeTum(out + "/ground_truth.tum", truth_poses);
  io::writeTum(out + "/online.tum", robot.onlinePoses());
  const core::OccupancyGridData grid =
      core::renderOccupancy(final_map.map(), final_map.freeSpace(), 0.05);
  io::writeMapServerMap(out + "/map.pgm", out + "/map.yaml", grid.cells, grid.width, grid.height,
                        grid.resolution, grid.origin_x, grid.origin_y);
  const TrajectoryError online = errorStats(robot.errors());
  const core::MapperCounters& counters = robot.counters();
  io::Json j = io::Json::object();
  j["world"] = world_path;
  j["start"] = io::Json::array();
  j["start"].push_back(start.x);
  j["start"].push_back(start.y);
  j["start"].push_back(start.yaw);
  j["legs"] = static_cast<int>(legs);
  j["legs_reached"] = result.reached;
  j["legs_failed"] = result.failed;
  j["scans"] = static_cast<long>(robot.errors().size());
  j["registered"] = static_cast<long>(counters.registered);
  j["rejected"] = static_cast<long>(counters.rejected);
  j["points_held"] = static_cast<long>(counters.held);  // hold_in_free_space, the live front end
  j["map_points"] = static_cast<long>(final_map.map().size());
  j["pose_error_rmse_m"] = online.rmse;
  j["pose_error_max_m"] = online.worst;
  j["final_trajectory_error_rmse_m"] = final_error.rmse;
  j["final_trajectory_error_max_m"] = final_error.worst;
  j["batch_loops"] = config.batch;
  if (corrected.map) {
    const LoopTruthCheck check = checkLoopsAgainstTruth(corrected.result.loops, truth_poses);
    j["batch"]["loops"] = corrected.result.kept;
    j["batch"]["loops_off_truth"] = check.off_truth;
    j["batch"]["loop_error_max_m"] = check.worst_xy;
    j["batch"]["loop_yaw_error_max_deg"] = check.worst_yaw * 180.0 / M_PI;
    j["batch"]["candidates"] = corrected.result.candidates;
    j["batch"]["matched"] = corrected.result.matched;
    j["batch"]["applied"] = corrected.result.applied;
    j["batch"]["front_loop_chi_max"] = corrected.result.front_loop_chi_max;
    j["batch"]["ms"] = corrected.ms + corrected.rebuild_ms;
  }
  j["sim_time_s"] = robot.simulatedSeconds();
  j["wall_s"] = wall_s;
  j["collisions"] = static_cast<long>(robot.base().collisions());
  j["escapes"] = result.escapes;
  std::vector<Eigen::Vector2d> map_points;
  map_points.reserve(final_map.map().size());
  for (const auto& p : final_map.map().points()) map_points.push_back(p.position);
  const core::MapVsWorld vs_world = core::compareMapToWorld(map_points, world);
  j["map_vs_world_rmse_m"] = vs_world.rmse_m;
  j["map_points_where_no_wall_is"] = static_cast<long>(vs_world.phantom);
  // Why each of them stayed: OUT/phantoms.csv.
  const PhantomSummary phantoms =
      writePhantomReport(out + "/phantoms.csv", final_map, world, truth_poses, robot.peopleTrack());
  j["map_points_where_no_wall_is_near_people"] = phantoms.near_person;
  const core::sim::PeopleContactCounts& contacts = robot.contacts().counts();
  j["people"] = config.people.count;
  j["people_contacts_robot_fault"] = static_cast<long>(contacts.robot_fault);
  j["people_contacts_robot_fault_standing"] = static_cast<long>(contacts.robot_fault_standing);
  j["people_contacts_person_fault"] = static_cast<long>(contacts.person_fault);
  io::writeJson(out + "/simmap.json", j);
  if (!config.quiet)
    std::printf(
        "simmap: %d/%zu legs reached, %zu scans, %zu map points, pose error rmse %.3f m "
        "max %.3f m (final trajectory rmse %.3f m), %zu collisions, %.0f s simulated in %.1f s; "
        "map vs world rmse %.3f m, %zu map points where no wall is\n",
        result.reached, legs, robot.errors().size(), final_map.map().size(), online.rmse,
        online.worst, final_error.rmse, static_cast<std::size_t>(robot.base().collisions()),
        robot.simulatedSeconds(), wall_s, vs_world.rmse_m, vs_world.phantom);
  return result.reached > 0 ? 0 : 1;
}

}  // namespace

int runSimMap(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {{"--world"},
                   {"--out"},
                   {"--start"},
                   {"--tour"},
                   {"--waypoints"},
                   {"--tour-mode", true},
                   {"--coverage-reach", true},
                   {"--coverage-cell", true},
                   {"--seed"},
                   {"--eps"},
                   {"--robot-radius"},
                   {"--loop-closure", true},
                   {"--batch-loops", true},
                   {"--reject-back-faces", true},
                   {"--degenerate-prior", true},
                   {"--people"},
                   {"--forget", true},
                   {"--hold", true},
                   {"--people-seed"},
                   {"--quiet", false}},
                  {});
  if (args.help()) {
    printCommandHelp("simmap");
    return 0;
  }
  const std::string world_path = args.required("--world");
  const std::string out = args.required("--out");
  const std::string start_text = args.required("--start");
  const auto seed = static_cast<std::uint64_t>(args.number("--seed", 1.0));
  const double radius = args.number("--robot-radius", 0.25);
  if (!(radius > 0.0)) throw UsageError("--robot-radius must be > 0");

  const io::MapServerMap world_map = io::readMapServerMap(world_path);
  const auto world = std::make_shared<const core::sim::OccupancyWorld>(io::toSimWorld(world_map));
  const io::PlannerMap truth = io::plannerMapFromMapServer(world_map);
  core::VoronoiPlannerConfig planner_config;
  planner_config.robot_radius = radius;
  planner_config.safety_margin = 0.1;
  // As config/planner.yaml: the taut shortcut runs along its bound round corners, and the
  // controller drives on the mapper's estimate, which can be a few centimetres off.
  planner_config.shortcut_margin = 0.1;
  const core::VoronoiPlanner planner(truth.sites, planner_config, truth.free);

  core::Pose2 start;
  if (start_text == "auto") {
    const auto picked = randomWaypoints(planner, truth.free, 1, radius + 0.3, seed + 7);
    if (picked.empty()) throw core::InputError(world_path + ": no free start pose found");
    start = picked.front();
  } else {
    start = parsePose("--start", start_text);
  }
  const std::vector<core::Pose2> waypoints =
      tourWaypoints(args, planner, truth.free, start, radius, seed);
  const TourConfig config = tourConfig(args, radius, seed);
  makeOutputDirectory(out);

  TourRobot robot(config, world, planner, truth.free, start);
  const auto wall0 = std::chrono::steady_clock::now();
  const TourLegs legs = robot.run(waypoints);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const core::BatchPassResult corrected = robot.finish();
  return writeSimMapOutputs(out, world_path, *world, start, waypoints.size(), legs, robot,
                            corrected, wall_s, config);
}

}  // namespace sparse_nav::offline
