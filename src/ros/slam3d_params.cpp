#include "sparse_nav/ros/slam3d_params.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sparse_nav/ros/params.hpp"

namespace sparse_nav::ros_params {
namespace {

/// The Mapper3d fields a user tunes (the rest keep the core's defaults, measured on BALM).
std::string loadMapper3d(const ros::NodeHandle& pnh, core::Mapper3dConfig& c) {
  int max_icp_points = static_cast<int>(c.max_icp_points);
  for (const std::string& error : {
           get(pnh, "eps_d", c.map.eps_d),
           get(pnh, "voxel", c.voxel),
           get(pnh, "min_range", c.min_range),
           get(pnh, "max_range", c.max_range),
           get(pnh, "max_icp_points", max_icp_points),
           get(pnh, "coarse_eps", c.coarse_eps),
           get(pnh, "rotation_search", c.rotation_search),
           get(pnh, "min_inlier_ratio", c.min_inlier_ratio),
       })
    if (!error.empty()) return error;
  if (max_icp_points < 0) return "parameter max_icp_points must be >= 0";
  c.max_icp_points = static_cast<std::size_t>(max_icp_points);
  // As map3d --coarse-eps: the coarse input voxel is at least the coarse map spacing.
  c.coarse_voxel = std::max(c.coarse_eps, c.voxel);
  if (const std::string problem = c.validate(); !problem.empty())
    return "parameter (mapper) " + problem;
  return {};
}

}  // namespace

std::string loadSlam3dParams(const ros::NodeHandle& pnh, Slam3dParams& params) {
  Slam3dParams p = params;
  if (std::string error = loadMapper3d(pnh, p.mapper); !error.empty()) return error;
  p.slice.eps_d = p.mapper.map.eps_d;
  for (const std::string& error : {
           get(pnh, "map_frame", p.map_frame),
           get(pnh, "odom_frame", p.odom_frame),
           get(pnh, "base_frame", p.base_frame),
           get(pnh, "use_odometry", p.use_odometry),
           get(pnh, "tf_timeout", p.tf_timeout),
           get(pnh, "queue_size", p.queue_size),
           get(pnh, "map_publish_period", p.map_publish_period),
           get(pnh, "transform_tolerance", p.transform_tolerance),
           get(pnh, "trajectory_max_poses", p.trajectory_max_poses),
           get(pnh, "map_file", p.map_file),
           get(pnh, "min_height", p.slice.min_height),
           get(pnh, "max_height", p.slice.max_height),
           get(pnh, "slice_eps", p.slice.eps_d),
       })
    if (!error.empty()) return error;
  if (p.map_frame.empty()) return "parameter map_frame must not be empty";
  if (p.base_frame.empty()) return "parameter base_frame must not be empty";
  if (p.map_frame == p.base_frame || (p.odometry() && p.map_frame == p.odom_frame))
    return "parameter map_frame must differ from odom_frame and base_frame";
  if (p.odometry() && p.odom_frame == p.base_frame)
    return "parameter odom_frame must differ from base_frame";
  if (!(p.tf_timeout >= 0.0) || p.tf_timeout > 10.0)
    return "parameter tf_timeout must be in [0, 10] s";
  if (p.queue_size < 1 || p.queue_size > 1000) return "parameter queue_size must be in [1, 1000]";
  if (!(p.map_publish_period >= 0.01) || p.map_publish_period > 3600.0)
    return "parameter map_publish_period must be in [0.01, 3600] s";
  if (!(p.transform_tolerance >= 0.0) || p.transform_tolerance > 10.0)
    return "parameter transform_tolerance must be in [0, 10] s";
  if (p.trajectory_max_poses < 2 || p.trajectory_max_poses > 10000000)
    return "parameter trajectory_max_poses must be in [2, 10000000]";
  if (const std::string problem = p.slice.validate(); !problem.empty())
    return "parameter (min_height, max_height, slice_eps) " + problem;
  params = p;
  return {};
}

std::string describe(const Slam3dParams& p) {
  std::ostringstream out;
  out << "map_frame " << p.map_frame << ", odom_frame "
      << (p.odometry() ? p.odom_frame : std::string("(none: constant velocity)")) << ", base_frame "
      << p.base_frame << ", eps_d " << p.mapper.map.eps_d << " m, voxel " << p.mapper.voxel
      << " m, range " << p.mapper.min_range << "-" << p.mapper.max_range << " m, max_icp_points "
      << p.mapper.max_icp_points << ", coarse_eps " << p.mapper.coarse_eps << " m, slice z in ["
      << p.slice.min_height << ", " << p.slice.max_height << "] m at " << p.slice.eps_d
      << " m, map_publish_period " << p.map_publish_period << " s, tf_timeout " << p.tf_timeout
      << " s, queue_size " << p.queue_size << ", map_file '" << p.map_file << "'";
  return out.str();
}

}  // namespace sparse_nav::ros_params
