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
#include "map_truth.hpp"
#include "output_dir.hpp"
#include "sparse_nav/core/batch_pass.hpp"
#include "sparse_nav/core/control/navigation_executor.hpp"
#include "sparse_nav/core/input_error.hpp"
#include "sparse_nav/core/mapper.hpp"
#include "sparse_nav/core/occupancy_render.hpp"
#include "sparse_nav/core/scan_points.hpp"
#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"
#include "sparse_nav/core/sim/walking_people.hpp"
#include "sparse_nav/core/voronoi_planner.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/io/map_server_map.hpp"
#include "sparse_nav/io/places.hpp"
#include "sparse_nav/io/planner_map.hpp"
#include "sparse_nav/io/sim_world.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav::offline {

namespace {

namespace ctl = core::control;

constexpr double kPhysicsStep = 0.01;  // s
constexpr int kControlEvery = 5;       // 20 Hz
constexpr int kScanEvery = 10;         // 10 Hz
constexpr int kOdomEvery = 2;          // 50 Hz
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

/// Waypoints that together see all of the world's free space: the free cells of a 1 m grid
/// (at least 0.4 m from the walls, where goals are drawn) are to be covered, a cell counts as seen
/// from a waypoint when it is within `reach` (m) and the straight line to it keeps 5 cm from
/// every wall point; candidates are the cells the robot may stop at (clearance >= `clearance`),
/// picked greedily by how many unseen cells each adds (set cover), until nothing is left to add.
std::vector<core::Pose2> coverageWaypoints(const core::VoronoiPlanner& planner,
                                           const core::FreeMask& free, double clearance,
                                           double reach) {
  constexpr double kCell = 1.0;
  const auto [x0, y0, x1, y1] = siteBounds(planner);
  std::vector<Eigen::Vector2d> targets, candidates;
  for (double y = y0 + 0.5 * kCell; y < y1; y += kCell)
    for (double x = x0 + 0.5 * kCell; x < x1; x += kCell) {
      const Eigen::Vector2d p(x, y);
      if (!free.isFree(p)) continue;
      const double c = planner.clearanceAt(p);
      if (c >= 0.4) targets.push_back(p);
      if (c >= clearance) candidates.push_back(p);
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
Eigen::Vector2d roomiestPointAround(const core::VoronoiPlanner& planner, const core::FreeMask& free,
                                    const Eigen::Vector2d& here, double step) {
  Eigen::Vector2d best = here;
  for (int k = 0; k < 16; ++k) {
    const Eigen::Vector2d c =
        here + step * Eigen::Vector2d(std::cos(k * M_PI / 8.0), std::sin(k * M_PI / 8.0));
    if (free.isFree(c) && planner.clearanceAt(c) > planner.clearanceAt(best)) best = c;
  }
  return best;
}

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
                   {"--seed"},
                   {"--eps"},
                   {"--robot-radius"},
                   {"--loop-closure", true},
                   {"--batch-loops", true},
                   {"--reject-back-faces", true},
                   {"--degenerate-prior", true},
                   {"--people"},
                   {"--forget", true},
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
  const int waypoint_count = static_cast<int>(args.number("--waypoints", 25.0));
  const std::string tour_mode = args.choice("--tour-mode", {"coverage", "random"});
  const double reach = args.number("--coverage-reach", kCoverageReach);
  if (!(reach > 0.0)) throw UsageError("--coverage-reach must be > 0");
  const bool quiet = args.has("--quiet");
  if (!(radius > 0.0)) throw UsageError("--robot-radius must be > 0");
  if (waypoint_count < 1 && !args.has("--tour")) throw UsageError("--waypoints must be >= 1");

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
  std::vector<core::Pose2> waypoints;
  if (args.has("--tour")) {
    for (const auto& [name, pose] : io::readPlaces(args.value("--tour", "")))
      waypoints.push_back(pose);
    waypoints = orderGreedily(waypoints, start);
  } else if (tour_mode == "coverage") {
    waypoints =
        orderByPath(coverageWaypoints(planner, truth.free, radius + 0.2, reach), start, planner);
  } else {
    waypoints = orderGreedily(
        randomWaypoints(planner, truth.free, waypoint_count, radius + 0.2, seed), start);
  }
  waypoints.push_back(start);  // close the loop: back to where the map began
  makeOutputDirectory(out);

  core::sim::DiffDriveConfig base_config;
  base_config.robot_radius = 0.2;
  core::sim::DiffDriveBase base(base_config, world, start);
  core::sim::LaserSimulator laser(core::sim::LaserSimConfig{}, seed);
  core::sim::OdometryNoise odom_noise(core::sim::OdometryNoiseConfig{}, seed + 1);
  // Walking people (the Simulator nodelet's), seen by the laser and mapped like anything else.
  core::sim::WalkingPeopleConfig people_config;
  people_config.count = static_cast<int>(args.number("--people", 0.0));
  people_config.seed = static_cast<std::uint64_t>(args.number("--people-seed", 1.0));
  if (const std::string e = people_config.validate(); !e.empty())
    throw UsageError(e.rfind("count", 0) == 0 ? "--people" + e.substr(5) : "--people: " + e);
  std::unique_ptr<core::sim::WalkingPeople> people;
  if (people_config.count > 0)
    people = std::make_unique<core::sim::WalkingPeople>(people_config, world, start.translation(),
                                                        base_config.robot_radius);
  core::sim::PeopleContacts people_contacts(base_config.robot_radius);
  // The robot's own navigation behaviour (safety stop, replanning, recoveries, supervision),
  // as the Controller nodelet runs it with config/controller.yaml's defaults.
  ctl::NavigationExecutorConfig nav_config;
  const ctl::TwoStageControllerConfig& control_config = nav_config.controller;
  nav_config.controller.nominal_period = kControlEvery * kPhysicsStep;
  nav_config.safety.robot_radius = radius;
  nav_config.safety.max_deceleration = nav_config.controller.limits.max_linear_acceleration;
  nav_config.control_rate = 1.0 / (kControlEvery * kPhysicsStep);
  nav_config.recovery.clear_obstacles = false;  // the planner here has no live obstacles
  ctl::NavigationExecutor executor(nav_config);
  const core::ScanPointsConfig scan_points_config;

  core::MapperConfig mapper_config;
  mapper_config.map.eps_d = args.number("--eps", mapper_config.map.eps_d);
  mapper_config.loop_closure = args.choice("--loop-closure", {"off", "on"}) == "on";
  // The simulated worlds' walls are thinner than eps_d, as in sim.launch.
  mapper_config.reject_back_faces = args.choice("--reject-back-faces", {"on", "off"}) == "on";
  mapper_config.degenerate_prior = args.number("--degenerate-prior", 0.4);
  // The map forgetting what the laser sees through (people): off by default, as it costs the
  // maze's tour (bench/RESULTS.md).
  mapper_config.forget_seen_through = args.choice("--forget", {"off", "on"}) == "on";
  // A bad value is the user's mistake (exit 2), not a failed job.
  if (const std::string problem = mapper_config.validate(); !problem.empty())
    throw UsageError(problem);
  // Batch loop closure after the tour, as `map` does (on unless the online back end is).
  const bool batch_on = args.has("--batch-loops")
                            ? args.choice("--batch-loops", {"on", "off"}) == "on"
                            : !mapper_config.loop_closure;
  if (batch_on && mapper_config.loop_closure)
    throw UsageError("--batch-loops on and --loop-closure on exclude each other");
  core::BatchLoopClosureConfig batch_config;
  batch_config.reject_back_faces = mapper_config.reject_back_faces;
  core::BatchPass batch(batch_config);
  auto live = std::make_unique<core::Mapper>(mapper_config);
  core::Mapper& mapper = *live;
  core::Pose2 odom, odom_at_scan, truth_at_odom = start;
  // The map frame is the world frame, so places stay valid. The odometry reading at the start
  // matters: the robot moves before its first scan, and that motion belongs in the first prior.
  mapper.setPose(start, odom);
  double t = 1.0;
  long step = 0;
  int legs_done = 0, legs_failed = 0;
  std::vector<double> errors;                 // online: the estimate when the scan was processed
  std::vector<io::StampedPose> truth_poses;   // the simulator's pose at each scan
  std::vector<io::StampedPose> online_poses;  // the front end's estimate at each scan
  const auto wall0 = std::chrono::steady_clock::now();
  ctl::VelocityCommand command;
  // Drives `path` to `goal` on the mapper's estimate, mapping every scan; true when the
  // controller reports success before `deadline` (simulated s).
  auto drive = [&](const std::vector<ctl::PathPoint>& path, const core::Pose2& goal,
                   double deadline) {
    if (const std::string refused = executor.followPath(path, goal, t); !refused.empty()) {
      if (!quiet) std::fprintf(stderr, "simmap: path refused: %s\n", refused.c_str());
      return false;
    }
    bool reached = false;
    while (t < deadline && executor.active()) {
      if (step % kControlEvery == 0) {
        // The robot drives on the mapper's estimate plus the odometry since its last scan, as
        // the nodelets do through tf map -> odom -> base_link.
        const core::Pose2 estimate = mapper.pose() * core::Pose2::between(odom_at_scan, odom);
        executor.updateVelocity(base.velocity(), t);
        ctl::NavigationStep s = executor.step(t, estimate, t);
        if (s.request_plan && s.outcome == ctl::NavigationOutcome::kNone) {
          const core::PlanResult replan =
              planner.plan(estimate.translation(), executor.goal().translation());
          std::vector<ctl::PathPoint> points;
          for (const auto& p : replan.path) points.push_back({p.x(), p.y()});
          const ctl::NavigationStep answer = executor.planResult(points, replan.reason, t);
          if (answer.outcome != ctl::NavigationOutcome::kNone) s = answer;
        }
        if (!quiet)
          for (const ctl::NavigationEvent& e : s.events)
            std::fprintf(stderr, "simmap: t=%.1f s at (%.2f, %.2f): %s\n", t, base.pose().x,
                         base.pose().y, e.text.c_str());
        command = s.publish ? s.command : ctl::VelocityCommand{0.0, 0.0};
        if (s.outcome != ctl::NavigationOutcome::kNone) {
          reached = s.outcome == ctl::NavigationOutcome::kSucceeded;
          if (!reached && !quiet)
            std::fprintf(stderr, "simmap: leg ended: %s\n", s.outcome_text.c_str());
        }
      }
      base.step(command, kPhysicsStep);
      if (people) {
        people->step(t, kPhysicsStep, base.pose().translation());
        people_contacts.update(base.pose(), base.velocity().v, people->people(),
                               people_config.radius);
      }
      t += kPhysicsStep;
      ++step;
      if (step % kOdomEvery == 0) {
        odom = odom_noise.apply(odom, core::Pose2::between(truth_at_odom, base.pose()));
        truth_at_odom = base.pose();
      }
      if (step % kScanEvery == 0) {
        const core::LaserScan scan = laser.scan(
            *world, base.pose(), t, people ? people->discs() : std::vector<core::sim::Disc>{});
        executor.updateScan(core::scanToPoints(scan, scan_points_config).points, t);
        const core::ScanUpdate up = mapper.processScan(scan, odom);
        if (batch_on) batch.record(scan, up, odom, mapper);
        odom_at_scan = odom;
        errors.push_back((up.pose.translation() - base.pose().translation()).norm());
        truth_poses.push_back({t, base.pose()});
        online_poses.push_back({t, up.pose});
      }
    }
    if (executor.active()) {
      executor.cancel();  // the leg's deadline
      if (!quiet) std::fprintf(stderr, "simmap: leg ended: its deadline passed\n");
    }
    return reached;
  };
  int escapes = 0;
  for (const core::Pose2& waypoint : waypoints) {
    core::PlanResult plan = planner.plan(base.pose().translation(), waypoint.translation());
    if (!plan.ok() && planner.clearanceAt(base.pose().translation()) < radius + 0.05) {
      // A leg that ended against a wall (the estimate was off) leaves the robot closer to it
      // than the planner accepts a start: back off to where it has room, then plan again.
      const Eigen::Vector2d here = base.pose().translation();
      const Eigen::Vector2d best = roomiestPointAround(planner, truth.free, here, 0.3);
      ++escapes;
      drive({{here.x(), here.y()}, {best.x(), best.y()}},
            core::Pose2(best.x(), best.y(), base.pose().yaw), t + 20.0);
      plan = planner.plan(base.pose().translation(), waypoint.translation());
    }
    if (!plan.ok()) {
      ++legs_failed;
      if (!quiet)
        std::fprintf(stderr, "simmap: leg to (%.2f, %.2f) skipped: %s\n", waypoint.x, waypoint.y,
                     plan.reason.c_str());
      continue;
    }
    std::vector<ctl::PathPoint> path;
    for (const auto& p : plan.path) path.push_back({p.x(), p.y()});
    // A mapping tour needs no heading at its waypoints (the laser sees all round): arrive in
    // the direction of travel instead of turning on the spot, where scan matching drifts most.
    core::Pose2 goal = waypoint;
    if (plan.path.size() >= 2) {
      const Eigen::Vector2d d = plan.path.back() - plan.path[plan.path.size() - 2];
      goal.yaw = std::atan2(d.y(), d.x());
    }
    const bool reached =
        drive(path, goal, t + 60.0 + 4.0 * plan.length / control_config.limits.max_linear_velocity);
    reached ? ++legs_done : ++legs_failed;
    if (!quiet)
      std::fprintf(
          stderr,
          "simmap: leg to (%.2f, %.2f, %.2f): %s at (%.2f, %.2f, %.2f), %llu collisions so far\n",
          goal.x, goal.y, goal.yaw, reached ? "reached" : "NOT reached", base.pose().x,
          base.pose().y, base.pose().yaw, static_cast<unsigned long long>(base.collisions()));
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const core::MapperCounters counters = mapper.counters();  // the live front end's
  core::BatchPassResult corrected;
  if (batch_on) {
    // The odometry edges take the front end's noise estimate (one model, one source).
    const core::OdometryNoiseAlphas noise = mapper.odometryNoise().odometryOnly(
        mapper_config.info_floor_xy, mapper_config.info_floor_yaw);
    live.reset();  // its map is rebuilt anyway: one map in memory, not two
    corrected = batch.run(mapper_config, &noise);
  }
  const core::Mapper& final_map = corrected.map ? *corrected.map : *live;

  io::saveMap(out + "/map", final_map.snapshot());
  // The final trajectory (loop closures revise past poses) beside the truth, for `eval`.
  std::vector<io::StampedPose> estimate = truth_poses;
  double final_sq = 0.0;
  double final_worst = 0.0;
  const auto& trajectory = final_map.trajectory();
  for (std::size_t i = 0; i < estimate.size() && i < trajectory.size(); ++i) {
    estimate[i].pose = trajectory[i];
    const double e = (trajectory[i].translation() - truth_poses[i].pose.translation()).norm();
    final_sq += e * e;
    final_worst = std::max(final_worst, e);
  }
  const double final_rmse =
      estimate.empty() ? 0.0 : std::sqrt(final_sq / static_cast<double>(estimate.size()));
  io::writeTum(out + "/trajectory.tum", estimate);
  io::writeTum(out + "/ground_truth.tum", truth_poses);
  io::writeTum(out + "/online.tum", online_poses);
  const core::OccupancyGridData grid =
      core::renderOccupancy(final_map.map(), final_map.freeSpace(), 0.05);
  io::writeMapServerMap(out + "/map.pgm", out + "/map.yaml", grid.cells, grid.width, grid.height,
                        grid.resolution, grid.origin_x, grid.origin_y);
  double sq = 0.0, worst = 0.0;
  for (double e : errors) {
    sq += e * e;
    worst = std::max(worst, e);
  }
  const double rmse = errors.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(errors.size()));
  io::Json j = io::Json::object();
  j["world"] = world_path;
  j["start"] = io::Json::array();
  j["start"].push_back(start.x);
  j["start"].push_back(start.y);
  j["start"].push_back(start.yaw);
  j["legs"] = static_cast<int>(waypoints.size());
  j["legs_reached"] = legs_done;
  j["legs_failed"] = legs_failed;
  j["scans"] = static_cast<long>(errors.size());
  j["registered"] = static_cast<long>(counters.registered);
  j["rejected"] = static_cast<long>(counters.rejected);
  j["map_points"] = static_cast<long>(final_map.map().size());
  j["pose_error_rmse_m"] = rmse;
  j["pose_error_max_m"] = worst;
  j["final_trajectory_error_rmse_m"] = final_rmse;
  j["final_trajectory_error_max_m"] = final_worst;
  j["batch_loops"] = batch_on;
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
  j["sim_time_s"] = t - 1.0;
  j["wall_s"] = wall_s;
  j["collisions"] = static_cast<long>(base.collisions());
  j["escapes"] = escapes;
  std::vector<Eigen::Vector2d> map_points;
  map_points.reserve(final_map.map().size());
  for (const auto& p : final_map.map().points()) map_points.push_back(p.position);
  const MapVsWorld vs_world = compareMapToWorld(map_points, *world);
  j["map_vs_world_rmse_m"] = vs_world.rmse_m;
  j["map_points_where_no_wall_is"] = static_cast<long>(vs_world.phantom);
  j["people"] = people_config.count;
  j["people_contacts_robot_fault"] = static_cast<long>(people_contacts.counts().robot_fault);
  j["people_contacts_robot_fault_standing"] =
      static_cast<long>(people_contacts.counts().robot_fault_standing);
  j["people_contacts_person_fault"] = static_cast<long>(people_contacts.counts().person_fault);
  io::writeJson(out + "/simmap.json", j);
  if (!quiet)
    std::printf(
        "simmap: %d/%zu legs reached, %zu scans, %zu map points, pose error rmse %.3f m "
        "max %.3f m (final trajectory rmse %.3f m), %zu collisions, %.0f s simulated in %.1f s; "
        "map vs world rmse %.3f m, %zu map points where no wall is\n",
        legs_done, waypoints.size(), errors.size(), final_map.map().size(), rmse, worst, final_rmse,
        static_cast<std::size_t>(base.collisions()), t - 1.0, wall_s, vs_world.rmse_m,
        vs_world.phantom);
  return legs_done > 0 ? 0 : 1;
}

}  // namespace sparse_nav::offline
