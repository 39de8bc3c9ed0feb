// sparse_nav_offline: offline SLAM and evaluation on recorded logs, no roscore needed.
// The contract (subcommands, output files, exit codes) is docs/DESIGN.md, "Offline tool".
// Exit codes: 0 ok, 1 the job failed, 2 bad usage or unreadable input, each failure with one
// line on stderr.

#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::offline {

const std::vector<Command> kCommands = {
    {"map", "LOG --out DIR [options]",
     "Builds a map from a CARMEN (.log/.clf, gzip too) or CoreSLAM exp1 log, or from a\n"
     "    rosbag (LaserScan; odometry from tf or an Odometry topic; converted as the\n"
     "    LaserBridge + Slam nodelets do). Writes DIR/trajectory.tum (one line per scan),\n"
     "    map.pcd, map.png, map.pgm + map.yaml (map_server, 0.05 m), map (sparse map file)\n"
     "    and stats.json.",
     "    --out DIR          output directory, created if missing\n"
     "    --eps METRES       minimum distance between map points (default 0.2)\n"
     "    --odometry MODE    log: the log's odometry is the prior; none: ignore it (default log)\n"
     "    --init MODE        correlative: coarse search before ICP; none: plain ICP\n"
     "                       (default correlative)\n"
     "    --icp METRIC       point-to-line or point-to-point (default point-to-line)\n"
     "    --batch-loops M    on or off: after the run, find loops against local submaps,\n"
     "                       optimise the pose graph and rebuild the map (default on)\n"
     "    --reject-back-faces M  off or on: ICP ignores far faces of walls thinner than\n"
     "                       eps (default off)\n"
     "    --degenerate-prior D  0..1: below this ICP degeneracy (a corridor) the position\n"
     "                       along it comes partly from odometry (default 0 = off)\n"
     "    --odom-alphas A1,A2,A3,A4  the odometry motion model's prior noise (default\n"
     "                       0.2,0.2,0.2,0.2, generic); the run estimates them unless\n"
     "    --adapt-odometry-noise M  on or off (default on); the estimate is in stats.json\n"
     "    --relocalize M     on or off: search the map for the pose when lost (default on)\n"
     "    --forget M         off or on: map points the laser sees through from forget_after\n"
     "                       places leave the map (people, opened doors; default off)\n"
     "    --hold M           off or on: a new point where the map saw free space waits\n"
     "                       until seen there as often (people walking by; default off)\n"
     "    --laser-mount M    log: the log's laser mounting (default); X,Y,YAW: this one\n"
     "                       (m, m, rad, laser on the odometry's reference point);\n"
     "                       estimate: fit it from a first pass's registrations against\n"
     "                       the odometry, then map with it (logs only; stats.json\n"
     "                       \"laser_mount\" holds the fit)\n"
     "    rosbag input only:\n"
     "    --scan-topic T     sensor_msgs/LaserScan topic (default scan; '/scan' matches too)\n"
     "    --base-frame F     robot base frame (default base_link)\n"
     "    --odom-frame F     odometry frame: tf F -> base frame is the prior (default odom);\n"
     "                       a bag without that tf is mapped without odometry\n"
     "    --odom-topic T     take the prior from this nav_msgs/Odometry topic instead of tf\n"
     "    --quiet            no progress bar, no summary on stdout\n",
     runMap},
    {"map3d", "DIR|BAG --out OUT [options]",
     "Builds a 3D sparse point map from a folder of PCD scans (x y z, ascii or binary),\n"
     "    in name order, or from the sensor_msgs/PointCloud2 messages of a rosbag, in bag\n"
     "    order; registered by point-to-plane ICP; no odometry needed. Writes\n"
     "    OUT/trajectory.tum (6-DoF, one line per scan), map.pcd, map.png (top view of the\n"
     "    walls) and stats.json (per-scan ms, map points, peak RSS).",
     "    --out DIR          output directory, created if missing\n"
     "    --eps METRES       minimum distance between map points (default 0.2)\n"
     "    --voxel METRES     registration input voxel (default 0.5; 0 = every point); map\n"
     "                       candidates use min(voxel, eps)\n"
     "    --prior P          none: constant velocity (default); FILE.tum: its increments\n"
     "                       are the motion prior, as odometry (pose i = scan i)\n"
     "    --stamps FILE.tum  take the trajectory's stamps from this file (poses ignored);\n"
     "                       default a bag's header stamps, else the --prior file's, else\n"
     "                       the scan index\n"
     "    --topic TOPIC      bags: the PointCloud2 topic (default the first in name order)\n"
     "    --min-range R      ignore points nearer than R (default 1 m: the robot itself)\n"
     "    --max-range R      ignore points farther than R (default 100 m)\n"
     "    --max-icp-points N at most N registration points, evenly strided (default 3000;\n"
     "                       0 = all)\n"
     "    --coarse-eps M     spacing of the coarse map of the coarse registration stage,\n"
     "                       which also sets its input voxel (default 1; 0 = no coarse stage)\n"
     "    --coarse-gate M    first correspondence gate of the coarse stage (default 4 m)\n"
     "    --quiet            no progress bar, no summary on stdout\n",
     runMap3d},
    {"eval", "REFERENCE TRAJ.tum [--json FILE] [--se3]",
     "Prints ATE and RPE (k = 1, 10, 50) of TRAJ.tum against the log's pose fields, or\n"
     "    against another trajectory when REFERENCE ends in .tum; pose i is compared with\n"
     "    scan i, so both must have one entry per scan. With --se3 (TUM reference only):\n"
     "    6-DoF poses, ATE after SE(3) alignment, RPE with the full 3D rotation.",
     "    --json FILE        also write the numbers as JSON\n"
     "    --se3              score full 6-DoF poses (3D trajectories, e.g. from map3d)\n",
     runEval},
    {"plan", "--map MAP --from A --to B --out DIR [options]",
     "Plans a path on a map with the Voronoi planner. MAP is a sparse map file (from 'map')\n"
     "    or a map_server YAML; A and B are x,y[,yaw] (m, rad) or place names. Writes\n"
     "    DIR/plan.png and DIR/plan.json (path, length, clearance, graph size, ms per stage,\n"
     "    or the failure reason). Exit 1 when there is no plan (plan.json says why).",
     "    --map MAP          sparse map file or map_server YAML\n"
     "    --from A, --to B   x,y[,yaw] or a name from --places\n"
     "    --places FILE      named places (places: Name: [x, y, yaw])\n"
     "    --robot-radius R   robot radius, the clearance every edge needs (default 0.25 m)\n"
     "    --safety-margin M  extra clearance for graph edges (default 0 m)\n"
     "    --shortcut MODE    on or off: line-of-sight shortcutting (default on)\n"
     "    --out DIR          output directory, created if missing\n",
     runPlan},
    {"simmap", "--world MAP.yaml --start x,y,yaw --out DIR [options]",
     "Maps a simulated world without ROS: the simulator core's robot (noisy 360-beam laser,\n"
     "    drifting odometry) drives a tour planned on the true world from its true pose (as a\n"
     "    user who sees the building), handed over in the robot's estimate frame, with its own\n"
     "    navigation behaviour (safety stop, replanning, recoveries: the Controller's);\n"
     "    every scan goes through the Mapper, reading only the odometry.\n"
     "    The map frame is the world frame. Writes DIR/map (sparse map file), DIR/map.pgm +\n"
     "    map.yaml, DIR/trajectory.tum (the final estimate per scan), DIR/ground_truth.tum and\n"
     "    DIR/online.tum (the front end's estimate when each scan came) and DIR/simmap.json\n"
     "    (legs, scans, pose error against the truth, collisions, batch loops checked against\n"
     "    the truth, the map against the true world: rmse and points where no wall is)\n"
     "    and DIR/phantoms.csv (per point where no wall is: when it joined, how close the\n"
     "    walking people came, what forgetting and the hold knew of it at the end).",
     "    --world MAP.yaml   map_server world (as the Simulator nodelet reads it)\n"
     "    --start x,y,yaw    start pose in the world (m, rad), or auto (a random free pose)\n"
     "    --tour FILE        visit these places (places file), in nearest-first order\n"
     "    --tour-mode M      without --tour: coverage (waypoints that together see every\n"
     "                       free cell within 6 m, in order along planned paths; default) or\n"
     "                       random (--waypoints seeded random ones)\n"
     "    --coverage-reach R how far a coverage waypoint sees (default 6 m)\n"
     "    --coverage-cell C  the grid of free cells to be seen (default 1 m; 0.5 sees the\n"
     "                       corners behind doorways too but drives longer, bench/RESULTS.md)\n"
     "    --waypoints N      random free waypoints to visit (default 25)\n"
     "    --seed N           waypoints, laser and odometry noise (default 1)\n"
     "    --eps METRES       minimum distance between map points (default 0.2)\n"
     "    --robot-radius R   clearance of the tour's paths (default 0.25 m)\n"
     "    --batch-loops M    on or off: batch loop closure after the tour, the saved map\n"
     "                       rebuilt at the corrected poses (default on)\n"
     "    --reject-back-faces M  on or off: ICP ignores far faces of thin walls (default on)\n"
     "    --degenerate-prior D  0..1: in corridors trust odometry along them (default 0.4)\n"
     "    --people N         N people walk in the world meanwhile (default 0)\n"
     "    --forget M         off or on: the map forgets what the laser sees through\n"
     "                       (default off)\n"
     "    --hold M           off or on: a new point where the map saw free space waits\n"
     "                       until seen there as often (people walking by; default off)\n"
     "    --people-seed N    their places and speeds (default 1)\n"
     "    --quiet            no summary on stdout\n"
     "    --out DIR          output directory, created if missing\n",
     runSimMap},
};

std::string commandUsage(const Command& c) {
  return std::string("  ") + kProgram + " " + c.name + " " + c.synopsis + "\n    " + c.summary +
         "\n" + c.options;
}

void printCommandHelp(const std::string& name) {
  for (const auto& c : kCommands)
    if (name == c.name) std::cout << "Usage:\n" << commandUsage(c);
}

namespace {

std::string usage() {
  std::string text = std::string("Usage: ") + kProgram +
                     " COMMAND [ARGS]\nOffline 2D SLAM on recorded laser logs.\n\nCommands:\n";
  for (const auto& c : kCommands) text += commandUsage(c) + "\n";
  text +=
      "Exit codes: 0 ok, 1 the job failed, 2 bad usage or unreadable input.\n"
      "Run '" +
      std::string(kProgram) + " COMMAND --help' for one command.\n";
  return text;
}

/// Error messages stay on one line even if a library puts a newline in one.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

int fail(int code, const std::string& message) {
  std::cout.flush();
  std::cerr << kProgram << ": " << oneLine(message) << std::endl;
  return code;
}

int run(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cout << usage();
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << usage();
    return 0;
  }
  const Command* command = nullptr;
  for (const auto& c : kCommands)
    if (args[0] == c.name) command = &c;
  if (command == nullptr)
    return fail(2, "unknown command '" + args[0] + "' (try '" + kProgram + " --help')");

  try {
    return command->run(std::vector<std::string>(args.begin() + 1, args.end()));
  } catch (const UsageError& e) {
    return fail(2, std::string(command->name) + ": " + e.what() + " (try '" + kProgram + " " +
                       command->name + " --help')");
  } catch (const core::InputError& e) {
    return fail(2, e.what());
  } catch (const std::bad_alloc&) {
    return fail(1, std::string(command->name) + " failed: out of memory");
  } catch (const std::exception& e) {
    return fail(1, std::string(command->name) + " failed: " + e.what());
  }
}

}  // namespace
}  // namespace sparse_nav::offline

int main(int argc, char** argv) { return sparse_nav::offline::run(argc, argv); }
