#pragma once
// ros::Time arithmetic that never throws. roscpp's `ros::Time - ros::Duration` and
// `ros::Time + ros::Duration` throw std::runtime_error ("Time is out of dual 32-bit range") when
// the result leaves [0, 2^32) s, and `ros::Time - ros::Time` throws ("Duration is out of dual
// 32-bit range") when the difference exceeds 2^31 s. Stamps near 0 (use_sim_time starting at 0,
// CARMEN logs, bags made with carmen_to_bag --time-offset) and garbage stamps from the wire must
// do neither: every stamp computation in the nodelets and tools goes through these, in integer
// nanoseconds, saturating at the ends of ros::Time's range.
//
// Note: a stamp of exactly 0 means "latest" to tf2 and "no clock yet" to roscpp; these
// functions treat it as the number 0 (a subtraction clamps there), callers decide what a zero
// stamp means for them.

#include <ros/duration.h>
#include <ros/time.h>

namespace sparse_nav::ros_time {

/// `t + seconds` (seconds may be negative), saturated to [ros::Time(0), ros::TIME_MAX]. NaN
/// leaves `t` unchanged; +inf / -inf give the ends of the range.
ros::Time addClamped(const ros::Time& t, double seconds);

/// `t - seconds`, never below `floor` (default 0; e.g. ros::Time(0, 1) to stay a valid stamp).
ros::Time subtractClamped(const ros::Time& t, double seconds,
                          const ros::Time& floor = ros::Time(0, 0));

/// `to - from` in seconds: negative when `to` is earlier. Exact to the nanosecond, any inputs.
double secondsBetween(const ros::Time& from, const ros::Time& to);

/// True when `stamp` is more than `tolerance` seconds earlier than `reference` (the rule
/// `stamp < reference - Duration(tolerance)` without forming a negative time).
bool olderThan(const ros::Time& stamp, const ros::Time& reference, double tolerance);

/// A ros::Duration of `seconds`, saturated to Duration's range (NaN: 0).
ros::Duration durationClamped(double seconds);

}  // namespace sparse_nav::ros_time
