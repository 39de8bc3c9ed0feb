// MapperConfig's checks and the names of the Mapper's states (mapper.hpp).
#include <cmath>
#include <string>

#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

const char* toString(ScanUpdate::Status s) {
  switch (s) {
    case ScanUpdate::Status::kFirst:
      return "first";
    case ScanUpdate::Status::kRegistered:
      return "registered";
    case ScanUpdate::Status::kRejected:
      return "rejected";
    case ScanUpdate::Status::kTooFewPoints:
      return "too_few_points";
  }
  return "unknown";
}

const char* toString(TrackingState s) {
  switch (s) {
    case TrackingState::kTracking:
      return "tracking";
    case TrackingState::kLost:
      return "lost";
    case TrackingState::kRelocalizing:
      return "relocalizing";
  }
  return "unknown";
}

std::string MapperConfig::validate() const {
  for (const std::string& e : {map.validate(), field.validate(), free_space.validate(),
                               scan.validate(), icp.validate(), search.validate()})
    if (!e.empty()) return e;
  if (field.radius < icp.max_correspondence_distance)
    return "field radius (" + std::to_string(field.radius) +
           ") must be >= icp max_correspondence_distance (" +
           std::to_string(icp.max_correspondence_distance) + ")";
  if (min_points < 3) return "min_points must be >= 3";
  if (forget_after < 1 || forget_after > 255) return "forget_after must be in [1, 255]";
  if (!(forget_margin >= 0.0) || !std::isfinite(forget_margin)) return "forget_margin must be >= 0";
  if (!(forget_max_range > 0.0) || !std::isfinite(forget_max_range))
    return "forget_max_range must be > 0";
  if (!(forget_min_incidence >= 0.0 && forget_min_incidence <= 1.0))
    return "forget_min_incidence must be in [0, 1]";
  if (!(forget_view_spacing >= 0.0) || !std::isfinite(forget_view_spacing))
    return "forget_view_spacing must be >= 0";
  if (!(icp_subsample >= 0.0)) return "icp_subsample must be >= 0 (0: no subsampling)";
  if (!(search_subsample > 0.0)) return "search_subsample must be > 0";
  if (!(info_effective_points > 0.0)) return "info_effective_points must be > 0";
  if (!(info_sigma_min > 0.0)) return "info_sigma_min must be > 0";
  if (!(info_floor_xy >= 0.0)) return "info_floor_xy must be >= 0";
  if (!(info_floor_yaw >= 0.0)) return "info_floor_yaw must be >= 0";
  if (!(normal_radius > 0.0)) return "normal_radius must be > 0";
  if (!(degenerate_prior >= 0.0 && degenerate_prior <= 1.0))
    return "degenerate_prior must be in [0, 1]";
  const std::pair<const char*, double> windows[] = {
      {"odom_alpha1", odom_alpha1},
      {"odom_alpha2", odom_alpha2},
      {"odom_alpha3", odom_alpha3},
      {"odom_alpha4", odom_alpha4},
      {"window_sigmas", window_sigmas},
      {"window_xy_base", window_xy_base},
      {"window_yaw_base", window_yaw_base},
      {"window_xy_max", window_xy_max},
      {"window_yaw_max", window_yaw_max},
      {"window_xy_no_odometry", window_xy_no_odometry},
      {"window_yaw_no_odometry", window_yaw_no_odometry}};
  for (const auto& [name, v] : windows)
    if (!(v >= 0.0) || !std::isfinite(v))
      return std::string(name) + " must be a finite value >= 0, got " + std::to_string(v);
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0))
    return "min_inlier_ratio must be in [0, 1]";
  if (std::string e = odometry_noise.validate(); !e.empty()) return e;
  if (std::string e = relocalizer.validate(); !e.empty()) return e;
  if (lost_after < 1) return "lost_after must be >= 1";
  if (relocalize_global_every < 1) return "relocalize_global_every must be >= 1";
  if (!(relocalize_global_min_score >= 0.0 && relocalize_global_min_score <= 1.0))
    return "relocalize_global_min_score must be in [0, 1]";
  if (relocalize_request_max_nodes < 1000) return "relocalize_request_max_nodes must be >= 1000";
  if (relocalize_confirm < 0) return "relocalize_confirm must be >= 0";
  if (relocalize_hypothesis_scans < 0 || relocalize_hypothesis_scans > 20)
    return "relocalize_hypothesis_scans must be in [0, 20]";
  if (!(relocalize_xy_min > 0.0) || !(relocalize_yaw_min > 0.0) ||
      !(relocalize_xy_local_max >= relocalize_xy_min) || !std::isfinite(relocalize_xy_local_max))
    return "relocalize_xy_min, relocalize_yaw_min must be > 0 and relocalize_xy_local_max >= "
           "relocalize_xy_min";
  if (!(relocalize_min_inlier_ratio >= 0.0 && relocalize_min_inlier_ratio <= 1.0))
    return "relocalize_min_inlier_ratio must be in [0, 1]";
  if (!(relocalize_max_rms > 0.0)) return "relocalize_max_rms must be > 0";
  if (!(relocalize_max_free_conflict >= 0.0 && relocalize_max_free_conflict <= 1.0))
    return "relocalize_max_free_conflict must be in [0, 1]";
  if (!(relocalize_max_see_through >= 0.0 && relocalize_max_see_through <= 1.0))
    return "relocalize_max_see_through must be in [0, 1]";
  if (std::string e = relocalize_view.validate(); !e.empty()) return e;
  if (!(max_rms_residual > 0.0)) return "max_rms_residual must be > 0";
  if (!(max_correction_xy > 0.0) || !(max_correction_yaw > 0.0))
    return "max_correction_xy and max_correction_yaw must be > 0";
  return {};
}

}  // namespace sparse_nav::core
