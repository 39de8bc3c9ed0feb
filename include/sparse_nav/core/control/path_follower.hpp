#pragma once
// Stage 1 of the two-stage controller: path following by Regulated Pure Pursuit,
//   S. Macenski, S. Singh, F. Martín, J. Ginés, "Regulated Pure Pursuit for Robot Path
//   Tracking", Autonomous Robots 47, 2023 (the law of Nav2's RPP controller; written here from
//   the paper, not from Nav2's code).
//
// Per cycle:
//  1. Progress: the robot's projection onto the path, searched forward from the last one within
//     progress_search_distance (the path is never followed backwards, and a path that loops
//     back near itself is not short-cut); the first call after a reset searches the whole path.
//  2. Adaptive lookahead L = clamp(|v| * lookahead_time, min_lookahead, max_lookahead).
//  3. Carrot: the first point on the path at distance L from the robot after the projection
//     (the path's end if it is nearer); in the base frame (x_c, y_c).
//  3a. (This package's addition, not the paper's.) Where the path bends between the robot and
//     the carrot, the chord to the carrot cuts the bend: by L^2 / 8R on a turn of radius R,
//     0.17 m for L = 0.6 m round a wall's end at R = 0.35 m, enough to touch it. While the
//     path's vertices stray more than max_chord_deviation from the path's own chord (from the
//     projection to the carrot), L shrinks (x 0.8,
//     down to min_chord_lookahead); the curvature heuristic then slows the robot on the bend.
//  4. Pure pursuit curvature (Coulter 1992): kappa = 2 y_c / (x_c^2 + y_c^2).
//  5. Regulated linear velocity (the paper's §3.2-3.3), the minimum of
//       curvature heuristic: v_max * min(1, (1/|kappa|) / regulated_min_radius),
//       proximity heuristic: v_max * clearance / clearance_distance when the clearance (from the
//         path points ahead within L, and the optional callback at the robot) is below
//         clearance_distance; scaled by clearance_gain,
//       approach: v_max * remaining / approach_distance near the end of the path,
//     never below min_regulated_velocity (min_approach_velocity on the approach).
//  6. w = v * kappa. Rotate to heading (the paper's §3.4): when the carrot is more than
//     rotate_to_heading_angle off the robot's heading, turn in place towards it instead
//     (w = rotate_gain * angle), so a robot facing away from its path never drives a loop; it
//     drives again once the carrot is within half that angle (hysteresis).
// The result is a desired command; TwoStageController applies the velocity limits.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/control/velocity_limiter.hpp"

namespace sparse_nav::core::control {

/// A path point in the map frame with the free distance around it (m; the planner knows it
/// from the Voronoi edge; +inf when unknown).
struct PathPoint {
  double x = 0.0;
  double y = 0.0;
  double clearance = std::numeric_limits<double>::infinity();
};

/// Clearance at a position (m), e.g. a distance-field lookup. Optional.
using ClearanceFunction = std::function<double(const Eigen::Vector2d&)>;

struct PurePursuitConfig {
  double desired_linear_velocity = 0.5;    ///< m/s, v_max of the regulation (before limits)
  double lookahead_time = 1.5;             ///< s
  double min_lookahead = 0.3;              ///< m
  double max_lookahead = 0.6;              ///< m (0.9 cut the corner of a 0.8 m door)
  double regulated_min_radius = 0.9;       ///< m, slow down on tighter curvature radii
  double clearance_distance = 0.5;         ///< m, slow down when clearance is below this
  double clearance_gain = 1.0;             ///< scale of the proximity heuristic, in (0, 1]
  double approach_distance = 0.6;          ///< m of path left where the approach slow-down starts
  double min_approach_velocity = 0.05;     ///< m/s
  double min_regulated_velocity = 0.1;     ///< m/s, floor of the curvature/proximity heuristics
  double rotate_to_heading_angle = 0.785;  ///< rad, turn in place when the carrot is further off
  double rotate_gain = 1.5;                ///< 1/s, w = gain * angle while turning in place
  double progress_search_distance = 2.0;   ///< m of path searched ahead of the last projection
  double max_chord_deviation = 0.05;       ///< m, step 3a; 0: off (the paper's lookahead)
  double min_chord_lookahead = 0.15;       ///< m, step 3a shrinks L no further
  std::string validate() const;
};

/// Where the robot is along the path; owned by the caller, advanced by followPath().
struct PathProgress {
  std::size_t segment = 0;  ///< index of the segment [i, i+1] holding the projection
  double t = 0.0;           ///< position on that segment, [0, 1]
  /// Turning in place (rotate to heading); left when the carrot is within half the angle.
  bool rotating = false;
  bool initialized = false;  ///< false: the next projection searches the whole path
};

struct PurePursuitResult {
  VelocityCommand command;           ///< desired, unlimited
  Eigen::Vector2d carrot{0.0, 0.0};  ///< map frame
  double lookahead = 0.0;
  double curvature = 0.0;
  double clearance = std::numeric_limits<double>::infinity();
  double remaining_length = 0.0;  ///< path length from the projection to the end
  bool rotating_to_heading = false;
};

/// One Regulated Pure Pursuit step. `path` must have at least 2 points (callers check);
/// `current_speed` is |v| now (sets the lookahead). Updates `progress`.
PurePursuitResult followPath(const Pose2& pose, double current_speed,
                             const std::vector<PathPoint>& path, PathProgress& progress,
                             const PurePursuitConfig& config,
                             const ClearanceFunction& clearance = nullptr);

/// Path length from `progress` to the end.
double remainingPathLength(const std::vector<PathPoint>& path, const PathProgress& progress);

}  // namespace sparse_nav::core::control
