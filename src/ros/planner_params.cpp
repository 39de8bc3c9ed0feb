#include "sparse_nav/ros/planner_params.hpp"

#include <XmlRpcValue.h>

#include <cctype>
#include <cmath>
#include <cstdio>

#include "sparse_nav/ros/params.hpp"

namespace sparse_nav::ros_params {

namespace {

bool isGraphNameToken(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

bool toNumber(XmlRpc::XmlRpcValue& v, double& out) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    out = static_cast<double>(v);
    return true;
  }
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    out = static_cast<int>(v);
    return true;
  }
  return false;
}

}  // namespace

std::string loadPlannerParams(const ros::NodeHandle& nh, PlannerNodeParams& p) {
  std::string sites = p.sites == PlannerSites::kMapPoints   ? "map_points"
                      : p.sites == PlannerSites::kOccupancy ? "occupancy"
                                                            : "auto";
  for (const std::string& error : {
           get(nh, "robot_radius", p.planner.robot_radius),
           get(nh, "safety_margin", p.planner.safety_margin),
           get(nh, "narrow_safety_margin", p.narrow_safety_margin),
           get(nh, "free_sample_step", p.planner.free_sample_step),
           get(nh, "max_connection_distance", p.planner.max_connection_distance),
           get(nh, "max_connection_candidates", p.planner.max_connection_candidates),
           get(nh, "shortcut", p.planner.shortcut),
           get(nh, "shortcut_margin", p.planner.shortcut_margin),
           get(nh, "shortcut_pull_sweeps", p.planner.shortcut_pull_sweeps),
           get(nh, "shortcut_alternatives", p.planner.shortcut_alternatives),
           get(nh, "alternative_penalty", p.planner.alternative_penalty),
           get(nh, "map_frame", p.map_frame),
           get(nh, "base_frame", p.base_frame),
           get(nh, "places_file", p.places_file),
           get(nh, "sites", sites),
           get(nh, "require_observed_free", p.require_observed_free),
           get(nh, "rebuild_period", p.rebuild_period),
           get(nh, "tf_timeout", p.tf_timeout),
           get(nh, "max_pruned_markers", p.max_pruned_markers),
           get(nh, "live_obstacles/enabled", p.live_obstacles),
           get(nh, "live_obstacles/unexplained_margin", p.live.unexplained_margin),
           get(nh, "live_obstacles/max_range", p.live.max_range),
           get(nh, "live_obstacles/persistence", p.live.persistence),
           get(nh, "live_obstacles/cell", p.live.cell),
           get(nh, "live_obstacles/see_through_margin", p.live.see_through_margin),
           get(nh, "live_obstacles/moving_age", p.live.moving_age),
           get(nh, "live_obstacles/moving_radius", p.live.moving_radius),
           get(nh, "live_obstacles/window_margin", p.live_planner.window_margin),
           get(nh, "live_obstacles/exit_margin", p.live_planner.exit_margin),
           get(nh, "live_obstacles/frame_step", p.live_planner.frame_step),
           get(nh, "live_obstacles/detour_factor", p.live_planner.detour_factor),
           get(nh, "live_obstacles/through_when_blocked", p.live_planner.through_when_blocked),
       })
    if (!error.empty()) return error;
  if (const std::string e = p.planner.validate(); !e.empty()) return "parameter " + e;
  if (!(p.narrow_safety_margin >= 0.0) || !(p.narrow_safety_margin <= p.planner.safety_margin))
    return "parameter narrow_safety_margin must be in [0, safety_margin " +
           std::to_string(p.planner.safety_margin) + "] m, got " +
           std::to_string(p.narrow_safety_margin);
  if (const std::string e = p.live.validate(); !e.empty()) return "parameter live_obstacles/" + e;
  if (const std::string e = p.live_planner.validate(); !e.empty())
    return "parameter live_obstacles/" + e;
  if (sites == "auto")
    p.sites = PlannerSites::kAuto;
  else if (sites == "map_points")
    p.sites = PlannerSites::kMapPoints;
  else if (sites == "occupancy")
    p.sites = PlannerSites::kOccupancy;
  else
    return "parameter sites must be auto, map_points or occupancy, got '" + sites + "'";
  if (p.map_frame.empty()) return "parameter map_frame must not be empty";
  if (p.base_frame.empty()) return "parameter base_frame must not be empty";
  if (p.map_frame == p.base_frame) return "parameter map_frame must differ from base_frame";
  if (!(p.rebuild_period >= 0.01) || p.rebuild_period > 3600.0)
    return "parameter rebuild_period must be in [0.01, 3600] s";
  if (!(p.tf_timeout >= 0.0) || p.tf_timeout > 10.0)
    return "parameter tf_timeout must be in [0, 10] s";
  if (p.max_pruned_markers < 0) return "parameter max_pruned_markers must be >= 0";
  return {};
}

std::string loadPlaces(const ros::NodeHandle& nh, std::map<std::string, core::Pose2>& places) {
  places.clear();
  if (!nh.hasParam("places")) return {};
  XmlRpc::XmlRpcValue root;
  if (!nh.getParam("places", root) || root.getType() != XmlRpc::XmlRpcValue::TypeStruct)
    return "parameter places must be a dictionary NAME: [x, y, yaw]";
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string& name = it->first;
    if (!isGraphNameToken(name))
      return "parameter places/" + name + ": a place name must match [A-Za-z][A-Za-z0-9_]*";
    XmlRpc::XmlRpcValue& v = it->second;
    double xyz[3] = {0.0, 0.0, 0.0};
    bool ok = v.getType() == XmlRpc::XmlRpcValue::TypeArray && v.size() == 3;
    for (int i = 0; ok && i < 3; ++i) ok = toNumber(v[i], xyz[i]) && std::isfinite(xyz[i]);
    if (!ok) return "parameter places/" + name + " must be [x, y, yaw] with finite numbers";
    places[name] = core::Pose2(xyz[0], xyz[1], xyz[2]);
  }
  return {};
}

std::string describePlanner(const PlannerNodeParams& params,
                            const std::map<std::string, core::Pose2>& places) {
  std::string names;
  for (const auto& [name, pose] : places)
    names += (names.empty() ? "" : ", ") + name + " (" + std::to_string(pose.x) + ", " +
             std::to_string(pose.y) + ", " + std::to_string(pose.yaw) + ")";
  const char* sites = params.sites == PlannerSites::kMapPoints   ? "map_points"
                      : params.sites == PlannerSites::kOccupancy ? "occupancy"
                                                                 : "auto";
  char line[512];
  std::snprintf(
      line, sizeof line,
      "robot_radius %.3f m, safety_margin %.3f m (narrow passages %.3f m), shortcut %s, sites %s, "
      "require_observed_free %s, map_frame %s, base_frame %s, rebuild_period %.2f s; "
      "places: ",
      params.planner.robot_radius, params.planner.safety_margin, params.narrow_safety_margin,
      params.planner.shortcut ? "on" : "off", sites,
      params.require_observed_free ? "true" : "false", params.map_frame.c_str(),
      params.base_frame.c_str(), params.rebuild_period);
  return line + (names.empty() ? std::string("none") : names);
}

}  // namespace sparse_nav::ros_params
