#pragma once
// CARMEN text logs (.log, .clf), as written by CARMEN's logger and by GMapping.
//
// Scans come from one message type per log, chosen from the whole file: FLASER if present, else
// ROBOTLASER1, else RAWLASER1. Loggers often write the same front laser twice (FLASER and
// ROBOTLASER1), so the other types are ignored (and counted) rather than read as extra scans.
//
//  FLASER n r1..rn x y theta odom_x odom_y odom_theta [ipc_timestamp hostname logger_timestamp]
//    logged_pose = (x, y, theta), odometry = (odom_x, odom_y, odom_theta).
//    Beam i is at -pi/2 + i*pi/n for n = 180 or 360 (CARMEN's convention for SICK scans of 1 or
//    0.5 degree without the last beam), at -pi/2 + i*pi/(n-1) for any other n (181 and 361
//    cover both ends), and a single beam looks straight ahead.
//    laser_in_base = (robot_frontlaser_offset, 0, 0) from the latest PARAM line.
//    range_max: the latest "PARAM robot_front_laser_max", else kCarmenDefaultRangeMax (80 m).
//      SICK LMS scanners write their "no return" codes as 80 m or more (81.91, 81.83, ...), so
//      80 m turns all of them into no-return readings. Logs that saturate lower without saying
//      so in a PARAM (ACES: 50.0, FHW: ~51.05, Orebro: 32.767) keep those readings; a SLAM
//      should cap the range it uses.
//    range_min = 0: tiny readings are left to the SLAM's filter.
//    stamp = ipc_timestamp; a log without timestamps (laserazosSM3.log) gets
//      index * kCarmenNoTimestampPeriod. A log mixing both is an error (it is usually a cut line).
//  ROBOTLASER1 laser_type start_angle fov angular_res max_range accuracy remission_mode
//      n r1..rn m rem1..remm laser_x laser_y laser_theta robot_x robot_y robot_theta
//      laser_tv laser_rv forward_safety_dist side_safety_dist turn_axis ipc_ts host logger_ts
//    Beam i at start_angle + i*angular_res, range_max = max_range, odometry = robot pose,
//    laser_in_base = robot^-1 * laser pose.
//  RAWLASER1 laser_type start_angle fov angular_res max_range accuracy remission_mode
//      n r1..rn m rem1..remm ipc_ts host logger_ts
//    As ROBOTLASER1 but without poses: laser_in_base from PARAM as for FLASER, odometry from
//    the ODOM lines (below). Used only in logs with neither FLASER nor ROBOTLASER1.
//  ODOM x y theta tv rv accel [ipc_ts host logger_ts]
//    Gives the odometry of scans that carry none of their own: the ODOM pose interpolated
//    linearly at the scan stamp; after the last ODOM the latest one, before the first ODOM the
//    first one. Counted in stats().odometry_lines.
//  PARAM name value ...: robot_frontlaser_offset and robot_front_laser_max are used, each from
//    the line on; other PARAMs, comments, blank lines and other messages (NEFF, TRUEPOS, SYNC,
//    RLASER, ...) are ignored and counted.
//
// Errors (core::InputError, "file:line: FLASER: expected 180 ranges, got 17"): wrong field
// counts, non-numbers, beam counts outside 1..kCarmenMaxBeams, non-finite poses or timestamps,
// and lines that do not start with a message name. NaN, inf and negative ranges are not errors.

#include <memory>
#include <string_view>

#include "sparse_nav/io/line_source.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::io {

inline constexpr double kCarmenDefaultRangeMax = 80.0;   ///< metres
inline constexpr double kCarmenNoTimestampPeriod = 0.1;  ///< seconds between untimed scans
inline constexpr long long kCarmenMaxBeams = 10000;

/// True if the first non-comment line of a log starts with a CARMEN message name.
bool looksLikeCarmen(std::string_view first_content_line);

/// A reader over `lines`; `survey` must come from surveyLines(*lines).
std::unique_ptr<LogReader> makeCarmenReader(std::unique_ptr<LineSource> lines,
                                            const LineSurvey& survey);

}  // namespace sparse_nav::io
