#include "sparse_nav/ros/slam_params.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "sparse_nav/ros/params.hpp"

namespace sparse_nav::ros_params {

const char* toString(SlamParams::Mode mode) {
  return mode == SlamParams::Mode::kLocalization ? "localization" : "mapping";
}

namespace {

std::string loadInitialPose(const ros::NodeHandle& pnh, std::optional<core::Pose2>& pose) {
  if (!pnh.hasParam("initial_pose")) return {};
  std::vector<double> v;
  if (!pnh.getParam("initial_pose", v))
    return "parameter initial_pose must be a list [x, y, yaw] of numbers (or [] for none)";
  if (v.empty()) {
    pose.reset();
    return {};
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    return "parameter initial_pose must be [x, y, yaw] (3 finite numbers, m and rad), got " +
           std::to_string(v.size()) + " values";
  pose = core::Pose2(v[0], v[1], v[2]);
  return {};
}

}  // namespace

std::string loadSlamParams(const ros::NodeHandle& pnh, SlamParams& params) {
  SlamParams p = params;
  std::string mode = toString(p.mode);
  for (const std::string& error : {
           get(pnh, "map_frame", p.map_frame),
           get(pnh, "odom_frame", p.odom_frame),
           get(pnh, "base_frame", p.base_frame),
           get(pnh, "use_odometry", p.use_odometry),
           get(pnh, "mode", mode),
           get(pnh, "map_file", p.map_file),
           get(pnh, "map_file_out", p.map_file_out),
           get(pnh, "autosave_period", p.autosave_period),
           loadInitialPose(pnh, p.initial_pose),
           get(pnh, "map_publish_period", p.map_publish_period),
           get(pnh, "map_resolution", p.map_resolution),
           get(pnh, "tf_queue_size", p.tf_queue_size),
           get(pnh, "lasers", p.lasers),
           get(pnh, "merge_window", p.merge_window),
           get(pnh, "transform_tolerance", p.transform_tolerance),
           get(pnh, "time_jump_tolerance", p.time_jump_tolerance),
           get(pnh, "record_scans", p.record_scans),
           get(pnh, "trajectory_max_poses", p.trajectory_max_poses),
           get(pnh, "loop_closure", p.loop_closure),
           get(pnh, "max_correction_step_xy", p.max_correction_step_xy),
           get(pnh, "max_correction_step_yaw", p.max_correction_step_yaw),
           get(pnh, "back_end/keyframe_distance", p.back_end.keyframe_distance),
           get(pnh, "back_end/keyframe_yaw", p.back_end.keyframe_yaw),
           get(pnh, "back_end/loop_min_travel", p.back_end.loop_min_travel),
           get(pnh, "back_end/loop_search_radius", p.back_end.loop_search_radius),
           get(pnh, "back_end/loop_node_stride", p.back_end.loop_node_stride),
           get(pnh, "back_end/loop_min_score", p.back_end.loop_min_score),
           get(pnh, "back_end/loop_agree_chi", p.back_end.loop_agree_chi),
           get(pnh, "back_end/online_corroboration", p.back_end.online_corroboration),
           get(pnh, "back_end/online_research_moved", p.back_end.online_research_moved),
           get(pnh, "diagnostic_period", p.diagnostic_period),
           get(pnh, "diagnostic_window", p.health.window),
           get(pnh, "diagnostic_rejection_warn", p.health.rejection_warn),
           get(pnh, "diagnostic_stale_after", p.health.stale_after),
           get(pnh, "diagnostic_recent", p.health.recent),
       })
    if (!error.empty()) return error;
  if (mode == "mapping") {
    p.mode = SlamParams::Mode::kMapping;
  } else if (mode == "localization") {
    p.mode = SlamParams::Mode::kLocalization;
  } else {
    return "parameter mode must be mapping or localization, got '" + mode + "'";
  }
  if (p.map_frame.empty()) return "parameter map_frame must not be empty";
  if (p.base_frame.empty()) return "parameter base_frame must not be empty";
  if (p.map_frame == p.base_frame || (p.odometry() && p.map_frame == p.odom_frame))
    return "parameter map_frame must differ from odom_frame and base_frame";
  if (p.odometry() && p.odom_frame == p.base_frame)
    return "parameter odom_frame must differ from base_frame";
  if (!(p.map_publish_period >= 0.01) || p.map_publish_period > 3600.0)
    return "parameter map_publish_period must be in [0.01, 3600] s";
  if (!(p.map_resolution >= 0.005) || p.map_resolution > 10.0)
    return "parameter map_resolution must be in [0.005, 10] m";
  if (p.tf_queue_size < 1 || p.tf_queue_size > 10000)
    return "parameter tf_queue_size must be in [1, 10000]";
  if (p.lasers < 1 || p.lasers > 16) return "parameter lasers must be in [1, 16]";
  if (!(p.merge_window >= 0.0) || p.merge_window > 1.0)
    return "parameter merge_window must be in [0, 1] s";
  if (!(p.transform_tolerance >= 0.0) || p.transform_tolerance > 10.0)
    return "parameter transform_tolerance must be in [0, 10] s";
  if (!(p.time_jump_tolerance >= 0.0) || !std::isfinite(p.time_jump_tolerance))
    return "parameter time_jump_tolerance must be >= 0 s";
  if (!(p.autosave_period >= 0.0) || p.autosave_period > 86400.0)
    return "parameter autosave_period must be in [0, 86400] s (0 = off)";
  if (p.autosave_period > 0.0 && p.map_file_out.empty())
    return "parameter autosave_period > 0 needs map_file_out (the file it writes)";
  if (p.autosave_period > 0.0 && p.mode == SlamParams::Mode::kLocalization)
    return "parameter autosave_period applies to mode: mapping (localization does not change "
           "the map)";
  if (p.trajectory_max_poses < 2 || p.trajectory_max_poses > 10000000)
    return "parameter trajectory_max_poses must be in [2, 10000000]";
  if (!(p.max_correction_step_xy > 0.0) || p.max_correction_step_xy > 100.0)
    return "parameter max_correction_step_xy must be in (0, 100] m";
  if (!(p.max_correction_step_yaw > 0.0) || p.max_correction_step_yaw > 2.0 * M_PI)
    return "parameter max_correction_step_yaw must be in (0, 2 pi] rad";
  if (!(p.diagnostic_period >= 0.05) || p.diagnostic_period > 3600.0)
    return "parameter diagnostic_period must be in [0.05, 3600] s";
  if (std::string error = p.health.validate(); !error.empty()) return "parameter " + error;
  if (std::string error = loadMapperConfig(pnh, p.mapper); !error.empty()) return error;
  if (p.mapper.localization_only && p.mode == SlamParams::Mode::kMapping && pnh.hasParam("mode"))
    return "parameter localization_only contradicts mode: mapping (use mode: localization)";
  if (p.mapper.localization_only) p.mode = SlamParams::Mode::kLocalization;
  p.mapper.localization_only = p.mode == SlamParams::Mode::kLocalization;
  p.back_end.reject_back_faces = p.mapper.reject_back_faces;  // matches as the front end does
  if (std::string error = p.back_end.validate(); !error.empty())
    return "parameter back_end/: " + error;
  if (p.loop_closure && p.mode == SlamParams::Mode::kMapping && !p.record_scans)
    return "parameter loop_closure needs record_scans: true (the back end works on the record)";
  params = p;
  return {};
}

std::string describe(const SlamParams& p) {
  std::ostringstream out;
  out << "mode " << toString(p.mode) << ", map_frame " << p.map_frame << ", odom_frame "
      << (p.odometry() ? p.odom_frame : std::string("(none: constant velocity)")) << ", base_frame "
      << p.base_frame << ", map_file '" << p.map_file << "', map_file_out '" << p.map_file_out
      << "', autosave_period " << p.autosave_period << " s, initial_pose ";
  if (p.initial_pose)
    out << "[" << p.initial_pose->x << ", " << p.initial_pose->y << ", " << p.initial_pose->yaw
        << "]";
  else
    out << "none";
  out << ", map_publish_period " << p.map_publish_period << " s, map_resolution "
      << p.map_resolution << " m, tf_queue_size " << p.tf_queue_size << ", lasers " << p.lasers
      << ", merge_window " << p.merge_window << " s, transform_tolerance " << p.transform_tolerance
      << " s, time_jump_tolerance " << p.time_jump_tolerance << " s, record_scans "
      << (p.record_scans ? "true" : "false") << ", trajectory_max_poses " << p.trajectory_max_poses
      << ", loop_closure " << (p.loop_closure ? "true" : "false") << ", max_correction_step "
      << p.max_correction_step_xy << " m / " << p.max_correction_step_yaw
      << " rad, diagnostic_period " << p.diagnostic_period << " s (window " << p.health.window
      << " scans, rejection_warn " << p.health.rejection_warn << ", stale_after "
      << p.health.stale_after << " s, recent " << p.health.recent << " s)";
  return out.str();
}

}  // namespace sparse_nav::ros_params
