// sparse_nav_offline plan: the Voronoi planner (core/planner/voronoi_planner.hpp) on a saved map,
// from A to B; writes DIR/plan.png and DIR/plan.json (docs/DESIGN.md, "Offline tool").

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "output_dir.hpp"
#include "plan_picture.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/number_format.hpp"
#include "sparse_nav/io/places.hpp"
#include "sparse_nav/io/planner_map.hpp"

namespace sparse_nav::offline {
namespace {

struct PlanOptions {
  std::string map, from, to, places, out;
  core::VoronoiPlannerConfig config;
};

PlanOptions parsePlanOptions(const std::vector<std::string>& argv, bool& help) {
  const Args args(argv,
                  {{"--map", true},
                   {"--from", true},
                   {"--to", true},
                   {"--places", true},
                   {"--robot-radius", true},
                   {"--safety-margin", true},
                   {"--shortcut", true},
                   {"--out", true}},
                  {});
  help = args.help();
  PlanOptions o;
  if (help) return o;
  o.map = args.required("--map");
  o.from = args.required("--from");
  o.to = args.required("--to");
  o.out = args.required("--out");
  o.places = args.value("--places", "");
  o.config.robot_radius = args.number("--robot-radius", o.config.robot_radius);
  o.config.safety_margin = args.number("--safety-margin", o.config.safety_margin);
  o.config.shortcut = args.choice("--shortcut", {"on", "off"}) == "on";
  if (const std::string problem = o.config.validate(); !problem.empty()) throw UsageError(problem);
  return o;
}

/// "x,y" or "x,y,yaw" (m, rad), else nullopt.
std::optional<core::Pose2> parseCoordinates(const std::string& text) {
  std::vector<double> v;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    double value = 0.0;
    if (!io::parseDouble(text.substr(begin, comma - begin), value)) return std::nullopt;
    v.push_back(value);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (v.size() != 2 && v.size() != 3) return std::nullopt;
  return core::Pose2(v[0], v[1], v.size() == 3 ? v[2] : 0.0);
}

/// --from/--to: coordinates or a place name from --places.
core::Pose2 resolvePose(const std::string& option, const std::string& text,
                        const std::optional<io::Places>& places, const std::string& places_file) {
  if (const auto pose = parseCoordinates(text)) {
    if (!pose->isFinite()) throw UsageError(option + " '" + text + "': not finite");
    return *pose;
  }
  if (!places)
    throw UsageError(option + " '" + text + "' is neither x,y[,yaw] nor a place (no --places)");
  const auto it = places->find(text);
  if (it == places->end()) {
    std::string known;
    for (const auto& [name, pose] : *places) known += (known.empty() ? "" : ", ") + name;
    throw UsageError(option + ": unknown place '" + text + "' in " + places_file +
                     " (known: " + (known.empty() ? "none" : known) + ")");
  }
  return it->second;
}

io::Json pointJson(const Eigen::Vector2d& p) {
  io::Json a = io::Json::array();
  a.push_back(p.x());
  a.push_back(p.y());
  return a;
}

io::Json planJson(const PlanOptions& o, const io::PlannerMap& map,
                  const core::VoronoiPlanner& planner, const core::PlanResult& r,
                  const core::Pose2& from, const core::Pose2& to, double load_ms) {
  io::Json j = io::Json::object();
  j["success"] = r.ok();
  j["status"] = core::toString(r.status);
  j["reason"] = r.ok() ? std::string() : r.reason;
  j["map"] = o.map;
  j["map_source"] = map.source;
  for (const auto& [key, pose] : {std::pair{"from", from}, std::pair{"to", to}}) {
    io::Json a = io::Json::array();
    a.push_back(pose.x);
    a.push_back(pose.y);
    a.push_back(pose.yaw);
    j[key] = a;
  }
  j["robot_radius_m"] = o.config.robot_radius;
  j["safety_margin_m"] = o.config.safety_margin;
  j["shortcut"] = o.config.shortcut;
  io::Json path = io::Json::array();
  for (const auto& p : r.path) path.push_back(pointJson(p));
  j["path"] = path;
  if (r.ok()) {
    j["length_m"] = r.length;
    j["length_unshortcut_m"] = r.length_unshortcut;
    j["min_clearance_m"] = r.min_clearance;
  } else {
    j["length_m"] = nullptr;
    j["length_unshortcut_m"] = nullptr;
    j["min_clearance_m"] = nullptr;
  }
  j["sites"] = planner.sites().size();
  j["graph_vertices"] = planner.graph().vertexCount();
  j["graph_edges"] = planner.graph().edgeCount();
  std::size_t hull = 0, clearance = 0, free = 0;
  for (const auto& e : planner.edges()) {
    hull += e.state == core::EdgeState::kPrunedHull;
    clearance += e.state == core::EdgeState::kPrunedClearance;
    free += e.state == core::EdgeState::kPrunedFreeSpace;
  }
  j["voronoi_edges"] = planner.edges().size();
  j["pruned_hull"] = hull;
  j["pruned_clearance"] = clearance;
  j["pruned_free_space"] = free;
  const auto& t = planner.buildTimings();
  j["load_ms"] = load_ms;
  j["voronoi_ms"] = t.voronoi_ms;
  j["hull_ms"] = t.hull_ms;
  j["prune_ms"] = t.prune_ms;
  j["graph_ms"] = t.graph_ms;
  j["region_ms"] = t.region_ms;
  j["connect_ms"] = r.connect_ms;
  j["astar_ms"] = r.astar_ms;
  j["shortcut_ms"] = r.shortcut_ms;
  j["total_ms"] = t.total_ms + r.total_ms;  // build + query, without loading the file
  return j;
}

}  // namespace

int runPlan(const std::vector<std::string>& argv) {
  bool help = false;
  const PlanOptions o = parsePlanOptions(argv, help);
  if (help) {
    printCommandHelp("plan");
    return 0;
  }
  std::optional<io::Places> places;
  if (!o.places.empty()) places = io::readPlaces(o.places);
  const core::Pose2 from = resolvePose("--from", o.from, places, o.places);
  const core::Pose2 to = resolvePose("--to", o.to, places, o.places);
  makeOutputDirectory(o.out);

  const auto t0 = std::chrono::steady_clock::now();
  const io::PlannerMap map = io::loadPlannerMap(o.map);
  const double load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const core::VoronoiPlanner planner(map.sites, o.config, map.free);
  const core::PlanResult r = planner.plan(from.translation(), to.translation());

  io::writePng(o.out + "/plan.png",
               renderPlanPicture(planner, map.free, r, from.translation(), to.translation()));
  io::writeJson(o.out + "/plan.json", planJson(o, map, planner, r, from, to, load_ms));
  const auto& t = planner.buildTimings();
  if (!r.ok()) {
    std::cout.flush();
    std::cerr << kProgram << ": plan failed (" << core::toString(r.status) << "): " << r.reason
              << std::endl;
    return 1;
  }
  std::printf(
      "%zu sites, graph %zu vertices / %zu edges; build %.2f ms (voronoi %.2f, hull %.2f, "
      "prune %.2f, graph %.2f, regions %.2f), query %.3f ms\n",
      planner.sites().size(), planner.graph().vertexCount(), planner.graph().edgeCount(),
      t.total_ms, t.voronoi_ms, t.hull_ms, t.prune_ms, t.graph_ms, t.region_ms, r.total_ms);
  std::printf("path %.2f m (%.2f m before shortcutting), min clearance %.3f m, %zu points\n",
              r.length, r.length_unshortcut, r.min_clearance, r.path.size());
  std::printf("wrote %s/{plan.png,plan.json}\n", o.out.c_str());
  return 0;
}

}  // namespace sparse_nav::offline
