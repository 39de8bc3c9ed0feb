#include "sparse_nav/core/control/path_follower.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core::control {
namespace {

Eigen::Vector2d at(const std::vector<PathPoint>& path, std::size_t i) {
  return {path[i].x, path[i].y};
}

Eigen::Vector2d pointOf(const std::vector<PathPoint>& path, const PathProgress& p) {
  if (p.segment + 1 >= path.size()) return at(path, path.size() - 1);
  return at(path, p.segment) + p.t * (at(path, p.segment + 1) - at(path, p.segment));
}

/// The robot's projection onto the segments from `progress` forward, within `search` metres of
/// path length. Only forward: progress never decreases.
PathProgress project(const Eigen::Vector2d& robot, const std::vector<PathPoint>& path,
                     const PathProgress& progress, double search) {
  PathProgress best = progress;
  double best_d2 = (pointOf(path, progress) - robot).squaredNorm();
  double walked = 0.0;
  for (std::size_t i = progress.segment; i + 1 < path.size(); ++i) {
    const Eigen::Vector2d a = at(path, i), b = at(path, i + 1);
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    double t = len2 > 0.0 ? std::clamp((robot - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    if (i == progress.segment) t = std::max(t, progress.t);
    const double d2 = (a + t * ab - robot).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.segment = i;
      best.t = t;
    }
    walked += std::sqrt(len2) * (i == progress.segment ? 1.0 - progress.t : 1.0);
    if (walked > search) break;
  }
  return best;
}

/// The carrot at Euclidean distance `lookahead` from the robot: the far intersection of that
/// circle with the path after the projection (the path's end if it is nearer). Returns the
/// carrot's segment.
std::size_t findCarrot(const Eigen::Vector2d& robot, const std::vector<PathPoint>& path,
                       const PathProgress& progress, double lookahead, Eigen::Vector2d& carrot) {
  carrot = at(path, path.size() - 1);
  for (std::size_t i = progress.segment; i + 1 < path.size(); ++i) {
    const Eigen::Vector2d a = i == progress.segment ? pointOf(path, progress) : at(path, i);
    const Eigen::Vector2d b = at(path, i + 1);
    if ((b - robot).norm() < lookahead) continue;
    // |a + s (b - a) - robot| = L, s in [0, 1]; the larger root (b is outside the circle).
    const Eigen::Vector2d d = b - a, f = a - robot;
    const double qa = d.squaredNorm(), qb = 2.0 * f.dot(d),
                 qc = f.squaredNorm() - lookahead * lookahead;
    const double disc = std::max(0.0, qb * qb - 4.0 * qa * qc);
    const double s = qa > 0.0 ? std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), 0.0, 1.0) : 1.0;
    carrot = a + s * d;
    return i;
  }
  return path.size() - 2;
}

/// How far the path between the projection and the carrot strays from its own chord (the
/// projection -> carrot segment): the largest distance of its vertices to it (m). The path's
/// bend, not the robot's offset from the path, which the curvature steers out anyway.
double chordDeviation(const std::vector<PathPoint>& path, const PathProgress& progress,
                      std::size_t carrot_segment, const Eigen::Vector2d& carrot) {
  const Eigen::Vector2d robot = pointOf(path, progress);
  const Eigen::Vector2d d = carrot - robot;
  const double len2 = d.squaredNorm();
  double worst = 0.0;
  for (std::size_t i = progress.segment + 1; i <= carrot_segment && i < path.size(); ++i) {
    const Eigen::Vector2d p = at(path, i);
    const double t = len2 > 0.0 ? std::clamp((p - robot).dot(d) / len2, 0.0, 1.0) : 0.0;
    worst = std::max(worst, (robot + t * d - p).norm());
  }
  return worst;
}

}  // namespace

std::string PurePursuitConfig::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  auto non_negative = [](double x) { return std::isfinite(x) && x >= 0.0; };
  if (!positive(desired_linear_velocity)) return "desired_linear_velocity must be > 0";
  if (!non_negative(lookahead_time)) return "lookahead_time must be >= 0";
  if (!positive(min_lookahead)) return "min_lookahead must be > 0";
  if (!(std::isfinite(max_lookahead) && max_lookahead >= min_lookahead))
    return "max_lookahead must be >= min_lookahead";
  if (!non_negative(regulated_min_radius)) return "regulated_min_radius must be >= 0";
  if (!non_negative(clearance_distance)) return "clearance_distance must be >= 0";
  if (!(positive(clearance_gain) && clearance_gain <= 1.0))
    return "clearance_gain must be in (0, 1]";
  if (!non_negative(approach_distance)) return "approach_distance must be >= 0";
  if (!(non_negative(min_approach_velocity) && min_approach_velocity <= desired_linear_velocity))
    return "min_approach_velocity must be in [0, desired_linear_velocity]";
  if (!(non_negative(min_regulated_velocity) && min_regulated_velocity <= desired_linear_velocity))
    return "min_regulated_velocity must be in [0, desired_linear_velocity]";
  if (!(positive(rotate_to_heading_angle) && rotate_to_heading_angle <= M_PI))
    return "rotate_to_heading_angle must be in (0, pi]";
  if (!positive(rotate_gain)) return "rotate_gain must be > 0";
  if (!positive(progress_search_distance)) return "progress_search_distance must be > 0";
  if (!non_negative(max_chord_deviation)) return "max_chord_deviation must be >= 0 (0: off)";
  if (!positive(min_chord_lookahead)) return "min_chord_lookahead must be > 0";
  return "";
}

double remainingPathLength(const std::vector<PathPoint>& path, const PathProgress& progress) {
  if (path.size() < 2 || progress.segment + 1 >= path.size()) return 0.0;
  double length = (at(path, progress.segment + 1) - pointOf(path, progress)).norm();
  for (std::size_t i = progress.segment + 1; i + 1 < path.size(); ++i)
    length += (at(path, i + 1) - at(path, i)).norm();
  return length;
}

PurePursuitResult followPath(const Pose2& pose, double current_speed,
                             const std::vector<PathPoint>& path, PathProgress& progress,
                             const PurePursuitConfig& c, const ClearanceFunction& clearance) {
  PurePursuitResult r;
  const Eigen::Vector2d robot(pose.x, pose.y);
  progress = project(
      robot, path, progress,
      progress.initialized ? c.progress_search_distance : std::numeric_limits<double>::infinity());
  progress.initialized = true;
  r.remaining_length = remainingPathLength(path, progress);

  // Adaptive lookahead (the paper's §3.1).
  r.lookahead =
      std::clamp(std::abs(current_speed) * c.lookahead_time, c.min_lookahead, c.max_lookahead);

  // Carrot: the far intersection of the lookahead circle with the path after the projection.
  // Where the chord to it cuts a bend by more than max_chord_deviation, a shorter lookahead
  // (step 3a in the header).
  std::size_t carrot_segment = findCarrot(robot, path, progress, r.lookahead, r.carrot);
  if (c.max_chord_deviation > 0.0) {
    const double floor = std::min(c.min_chord_lookahead, r.lookahead);
    while (r.lookahead > floor &&
           chordDeviation(path, progress, carrot_segment, r.carrot) > c.max_chord_deviation) {
      r.lookahead = std::max(floor, 0.8 * r.lookahead);
      carrot_segment = findCarrot(robot, path, progress, r.lookahead, r.carrot);
    }
  }

  // Clearance ahead: the path points between the projection and the carrot, and the callback.
  for (std::size_t i = progress.segment; i <= std::min(carrot_segment + 1, path.size() - 1); ++i)
    r.clearance = std::min(r.clearance, path[i].clearance);
  if (clearance) {
    const double here = clearance(robot);
    if (!std::isnan(here)) r.clearance = std::min(r.clearance, here);
  }

  // Carrot in the base frame, pure pursuit curvature.
  const Eigen::Vector2d local = pose.inverse().transform(r.carrot);
  const double l2 = local.squaredNorm();
  if (l2 < 1e-12) {
    r.command = {0.0, 0.0};
    return r;
  }
  r.curvature = 2.0 * local.y() / l2;
  const double heading_error = std::atan2(local.y(), local.x());

  // Rotate to heading (§3.4), with hysteresis.
  if (std::abs(heading_error) > c.rotate_to_heading_angle) progress.rotating = true;
  if (progress.rotating && std::abs(heading_error) < 0.5 * c.rotate_to_heading_angle)
    progress.rotating = false;
  if (progress.rotating) {
    r.rotating_to_heading = true;
    r.command = {0.0, c.rotate_gain * heading_error};
    return r;
  }

  // Regulated linear velocity (§3.2, §3.3).
  const double v_max = c.desired_linear_velocity;
  double v = v_max;
  if (std::abs(r.curvature) > 1e-9) {
    const double radius = 1.0 / std::abs(r.curvature);
    if (radius < c.regulated_min_radius) v = std::min(v, v_max * radius / c.regulated_min_radius);
  }
  if (r.clearance < c.clearance_distance)
    v = std::min(v, v_max * c.clearance_gain * std::max(0.0, r.clearance) / c.clearance_distance);
  v = std::max(v, c.min_regulated_velocity);
  if (r.remaining_length < c.approach_distance && c.approach_distance > 0.0) {
    const double v_approach = v_max * r.remaining_length / c.approach_distance;
    v = std::min(v, std::max(v_approach, c.min_approach_velocity));
  }
  r.command = {v, v * r.curvature};
  return r;
}

}  // namespace sparse_nav::core::control
