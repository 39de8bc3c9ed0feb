#include "sparse_nav/ros/time_math.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace sparse_nav::ros_time {
namespace {

// ros::Time holds [0, 2^32 - 1] s + [0, 1e9) ns; ros::Duration [-2^31, 2^31 - 1] s + ns.
constexpr std::int64_t kMaxTimeNs = 4294967295LL * 1000000000LL + 999999999LL;
constexpr std::int64_t kMaxDurationNs = 2147483647LL * 1000000000LL + 999999999LL;
constexpr std::int64_t kMinDurationNs = -2147483648LL * 1000000000LL;

/// `seconds` in nanoseconds, saturated to +-(2^62) (far beyond any time difference).
std::int64_t toNs(double seconds) {
  constexpr double kLimit = 4.6e18;
  const double ns = seconds * 1e9;
  if (ns >= kLimit) return static_cast<std::int64_t>(kLimit);
  if (ns <= -kLimit) return -static_cast<std::int64_t>(kLimit);
  return static_cast<std::int64_t>(std::llround(ns));
}

ros::Time fromNs(std::int64_t ns) {
  ros::Time t;
  if (ns <= 0) return t;
  t.fromNSec(static_cast<std::uint64_t>(std::min(ns, kMaxTimeNs)));
  return t;
}

std::int64_t ns(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }

}  // namespace

ros::Time addClamped(const ros::Time& t, double seconds) {
  if (std::isnan(seconds)) return t;
  return fromNs(ns(t) + toNs(seconds));  // |ns(t)| < 2^63 - 2^62: no overflow
}

ros::Time subtractClamped(const ros::Time& t, double seconds, const ros::Time& floor) {
  if (std::isnan(seconds)) return t < floor ? floor : t;
  const ros::Time r = fromNs(ns(t) - toNs(seconds));
  return r < floor ? floor : r;
}

double secondsBetween(const ros::Time& from, const ros::Time& to) {
  return static_cast<double>(ns(to) - ns(from)) * 1e-9;
}

bool olderThan(const ros::Time& stamp, const ros::Time& reference, double tolerance) {
  if (std::isnan(tolerance)) return false;
  return ns(reference) - ns(stamp) > toNs(tolerance);
}

ros::Duration durationClamped(double seconds) {
  ros::Duration d(0, 0);
  if (std::isnan(seconds)) return d;
  d.fromNSec(std::clamp(toNs(seconds), kMinDurationNs, kMaxDurationNs));
  return d;
}

}  // namespace sparse_nav::ros_time
