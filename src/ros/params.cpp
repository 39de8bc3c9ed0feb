#include "sparse_nav/ros/params.hpp"

#include <functional>
#include <sstream>
#include <vector>

namespace sparse_nav::ros_params {

namespace {

template <typename T>
std::string getTyped(const ros::NodeHandle& nh, const std::string& name, T& value,
                     const char* type) {
  if (!nh.hasParam(name)) return {};
  T v{};
  if (!nh.getParam(name, v)) return "parameter " + name + " must be " + type;
  value = v;
  return {};
}

const char* initName(core::MapperConfig::Init i) {
  return i == core::MapperConfig::Init::kNone ? "none" : "correlative";
}
const char* metricName(core::IcpConfig::Metric m) {
  return m == core::IcpConfig::Metric::kPointToPoint ? "point_to_point" : "point_to_line";
}
const char* rejectionName(core::IcpConfig::Rejection r) {
  return r == core::IcpConfig::Rejection::kTrimmed ? "trimmed" : "cauchy";
}

using Entry = ParamEntry;

std::vector<Entry> table(core::MapperConfig& c) {
  auto d = [](std::string n, double& v) { return Entry{std::move(n), &v, nullptr, nullptr}; };
  auto i = [](std::string n, int& v) { return Entry{std::move(n), nullptr, &v, nullptr}; };
  auto b = [](std::string n, bool& v) { return Entry{std::move(n), nullptr, nullptr, &v}; };
  return {
      d("eps_d", c.map.eps_d),
      b("localization_only", c.localization_only),
      i("min_points", c.min_points),
      d("icp_subsample", c.icp_subsample),
      d("search_subsample", c.search_subsample),
      d("normal_radius", c.normal_radius),
      b("forget_seen_through", c.forget_seen_through),
      b("hold_in_free_space", c.hold_in_free_space),
      i("forget_after", c.forget_after),
      d("forget_margin", c.forget_margin),
      d("forget_max_range", c.forget_max_range),
      d("forget_min_incidence", c.forget_min_incidence),
      d("forget_view_spacing", c.forget_view_spacing),
      d("odom_alpha1", c.odom_alpha1),
      d("odom_alpha2", c.odom_alpha2),
      d("odom_alpha3", c.odom_alpha3),
      d("odom_alpha4", c.odom_alpha4),
      d("window_sigmas", c.window_sigmas),
      d("window_xy_base", c.window_xy_base),
      d("window_yaw_base", c.window_yaw_base),
      d("window_xy_max", c.window_xy_max),
      d("window_yaw_max", c.window_yaw_max),
      d("window_xy_no_odometry", c.window_xy_no_odometry),
      d("window_yaw_no_odometry", c.window_yaw_no_odometry),
      b("adapt_odometry_noise", c.adapt_odometry_noise),
      i("lost_after", c.lost_after),
      b("relocalize", c.relocalize),
      i("relocalize_global_every", c.relocalize_global_every),
      i("relocalize_confirm", c.relocalize_confirm),
      i("relocalize_hypothesis_scans", c.relocalize_hypothesis_scans),
      d("min_inlier_ratio", c.min_inlier_ratio),
      d("max_rms_residual", c.max_rms_residual),
      d("max_correction_xy", c.max_correction_xy),
      d("max_correction_yaw", c.max_correction_yaw),
      b("reject_back_faces", c.reject_back_faces),
      d("degenerate_prior", c.degenerate_prior),
      d("loop/info_effective_points", c.info_effective_points),
      d("loop/info_sigma_min", c.info_sigma_min),
      d("loop/info_floor_xy", c.info_floor_xy),
      d("loop/info_floor_yaw", c.info_floor_yaw),
      d("field/resolution", c.field.resolution),
      d("field/radius", c.field.radius),
      d("field/score_sigma", c.field.score_sigma),
      d("field/segment_half_length", c.field.segment_half_length),
      d("free_space/resolution", c.free_space.resolution),
      d("free_space/max_ray_length", c.free_space.max_ray_length),
      d("scan/min_range", c.scan.min_range),
      d("scan/max_range", c.scan.max_range),
      i("icp/max_iterations", c.icp.max_iterations),
      d("icp/max_correspondence_distance", c.icp.max_correspondence_distance),
      d("icp/min_correspondence_distance", c.icp.min_correspondence_distance),
      d("icp/trim_ratio", c.icp.trim_ratio),
      d("icp/cauchy_scale", c.icp.cauchy_scale),
      d("icp/convergence_translation", c.icp.convergence_translation),
      d("icp/convergence_rotation", c.icp.convergence_rotation),
      d("icp/prior_sigma_xy", c.icp.prior_sigma_xy),
      d("icp/prior_sigma_yaw", c.icp.prior_sigma_yaw),
      d("icp/residual_sigma", c.icp.residual_sigma),
      d("search/coarse_yaw_step", c.search.coarse_yaw_step),
      d("search/fine_yaw_step", c.search.fine_yaw_step),
      i("search/coarse_candidates", c.search.coarse_candidates),
      d("search/translation_penalty", c.search.translation_penalty),
      d("search/rotation_penalty", c.search.rotation_penalty),
  };
}

}  // namespace

std::string get(const ros::NodeHandle& nh, const std::string& name, double& value) {
  return getTyped(nh, name, value, "a number");
}
std::string get(const ros::NodeHandle& nh, const std::string& name, int& value) {
  return getTyped(nh, name, value, "an integer");
}
std::string get(const ros::NodeHandle& nh, const std::string& name, bool& value) {
  return getTyped(nh, name, value, "a boolean");
}
std::string get(const ros::NodeHandle& nh, const std::string& name, std::string& value) {
  return getTyped(nh, name, value, "a string");
}
std::string get(const ros::NodeHandle& nh, const std::string& name, std::vector<double>& value) {
  return getTyped(nh, name, value, "a list of numbers");
}

std::string loadTable(const ros::NodeHandle& nh, const std::vector<ParamEntry>& table) {
  for (const ParamEntry& e : table) {
    std::string error;
    if (e.d) error = get(nh, e.name, *e.d);
    if (e.i) error = get(nh, e.name, *e.i);
    if (e.b) error = get(nh, e.name, *e.b);
    if (!error.empty()) return error;
  }
  return {};
}

std::string describeTable(const std::vector<ParamEntry>& table) {
  std::ostringstream out;
  for (const ParamEntry& e : table) {
    out << e.name << ": ";
    if (e.d) out << *e.d;
    if (e.i) out << *e.i;
    if (e.b) out << (*e.b ? "true" : "false");
    out << "\n";
  }
  return out.str();
}

std::string loadMapperConfig(const ros::NodeHandle& nh, core::MapperConfig& config) {
  core::MapperConfig c = config;
  if (std::string error = loadTable(nh, table(c)); !error.empty()) return error;

  std::string s = initName(c.init);
  if (std::string e = get(nh, "init", s); !e.empty()) return e;
  if (s == "correlative") {
    c.init = core::MapperConfig::Init::kCorrelative;
  } else if (s == "none") {
    c.init = core::MapperConfig::Init::kNone;
  } else {
    return "parameter init must be correlative or none, got '" + s + "'";
  }
  s = metricName(c.icp.metric);
  if (std::string e = get(nh, "icp/metric", s); !e.empty()) return e;
  if (s == "point_to_line") {
    c.icp.metric = core::IcpConfig::Metric::kPointToLine;
  } else if (s == "point_to_point") {
    c.icp.metric = core::IcpConfig::Metric::kPointToPoint;
  } else {
    return "parameter icp/metric must be point_to_line or point_to_point, got '" + s + "'";
  }
  s = rejectionName(c.icp.rejection);
  if (std::string e = get(nh, "icp/rejection", s); !e.empty()) return e;
  if (s == "cauchy") {
    c.icp.rejection = core::IcpConfig::Rejection::kCauchy;
  } else if (s == "trimmed") {
    c.icp.rejection = core::IcpConfig::Rejection::kTrimmed;
  } else {
    return "parameter icp/rejection must be cauchy or trimmed, got '" + s + "'";
  }

  // The core's messages name the field; the prefix names the parameter group it came from.
  const std::pair<const char*, std::string> groups[] = {
      {"", c.map.validate()},  // names eps_d itself
      {"field/", c.field.validate()},   {"free_space/", c.free_space.validate()},
      {"scan/", c.scan.validate()},     {"icp/", c.icp.validate()},
      {"search/", c.search.validate()},
  };
  for (const auto& [group, error] : groups)
    if (!error.empty()) return "parameter " + std::string(group) + (*group ? ": " : "") + error;
  if (const std::string error = c.validate(); !error.empty()) return "parameter " + error;
  config = c;
  return {};
}

std::string describe(const core::MapperConfig& config) {
  core::MapperConfig c = config;
  std::ostringstream out;
  out << "init: " << initName(c.init) << "\n"
      << "icp/metric: " << metricName(c.icp.metric) << "\n"
      << "icp/rejection: " << rejectionName(c.icp.rejection) << "\n";
  out << describeTable(table(c));
  return out.str();
}

}  // namespace sparse_nav::ros_params
