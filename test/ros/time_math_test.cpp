// ros_time (ros/time_math.hpp): stamp arithmetic that never throws, near 0 and at the top of
// ros::Time's range, against what roscpp's own operators do (no roscore needed).
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

TEST(TimeMath, RoscppThrowsWhereTheHelpersDoNot) {
  // The bug of issue 17: the time-jump rule's last_stamp - Duration(1.0) at a 1 ms stamp.
  const ros::Time early(0, 1000000);
  EXPECT_THROW(early - ros::Duration(1.0), std::runtime_error);
  EXPECT_NO_THROW(ros_time::subtractClamped(early, 1.0));
  EXPECT_EQ(ros_time::subtractClamped(early, 1.0), ros::Time(0, 0));
  EXPECT_EQ(ros_time::subtractClamped(early, 1.0, ros::Time(0, 1)), ros::Time(0, 1));
  // A difference beyond a Duration's 2^31 s.
  const ros::Time late(4000000000u, 0);
  EXPECT_THROW(early - late, std::runtime_error);
  EXPECT_NEAR(ros_time::secondsBetween(late, early), -3999999999.999, 1e-3);
  // Past the top.
  EXPECT_THROW(ros::TIME_MAX + ros::Duration(1.0), std::runtime_error);
  EXPECT_EQ(ros_time::addClamped(ros::TIME_MAX, 1.0), ros::TIME_MAX);
}

TEST(TimeMath, AddAndSubtract) {
  const ros::Time t(10, 500000000);
  EXPECT_EQ(ros_time::addClamped(t, 0.25), ros::Time(10, 750000000));
  EXPECT_EQ(ros_time::addClamped(t, -10.5), ros::Time(0, 0));
  EXPECT_EQ(ros_time::addClamped(t, -11.0), ros::Time(0, 0));
  EXPECT_EQ(ros_time::addClamped(t, kNaN), t);
  EXPECT_EQ(ros_time::addClamped(t, kInf), ros::TIME_MAX);
  EXPECT_EQ(ros_time::addClamped(t, -kInf), ros::Time(0, 0));
  EXPECT_EQ(ros_time::subtractClamped(t, 0.5), ros::Time(10, 0));
  EXPECT_EQ(ros_time::subtractClamped(t, -0.5), ros::Time(11, 0));
  EXPECT_EQ(ros_time::subtractClamped(t, 5.0, ros::Time(6, 0)), ros::Time(6, 0));
  EXPECT_EQ(ros_time::subtractClamped(t, kNaN), t);
}

TEST(TimeMath, SecondsBetweenAndOlderThan) {
  const ros::Time a(1, 0), b(3, 500000000);
  EXPECT_DOUBLE_EQ(ros_time::secondsBetween(a, b), 2.5);
  EXPECT_DOUBLE_EQ(ros_time::secondsBetween(b, a), -2.5);
  EXPECT_DOUBLE_EQ(ros_time::secondsBetween(ros::Time(0, 0), ros::TIME_MAX), ros::TIME_MAX.toSec());
  // olderThan(stamp, reference, tol) == stamp < reference - tol, also where that would throw.
  EXPECT_TRUE(ros_time::olderThan(a, b, 2.0));
  EXPECT_FALSE(ros_time::olderThan(a, b, 2.5));  // exactly the tolerance: not older
  EXPECT_FALSE(ros_time::olderThan(b, a, 0.0));
  const ros::Time early(0, 1000000), later(0, 900000000);
  EXPECT_FALSE(ros_time::olderThan(early, later, 1.0));
  EXPECT_TRUE(ros_time::olderThan(early, later, 0.5));
  EXPECT_FALSE(ros_time::olderThan(early, later, kNaN));
  EXPECT_FALSE(ros_time::olderThan(early, later, kInf));
  EXPECT_TRUE(ros_time::olderThan(ros::Time(0, 0), ros::TIME_MAX, 1e9));
}

TEST(TimeMath, DurationClamped) {
  EXPECT_EQ(ros_time::durationClamped(1.5), ros::Duration(1, 500000000));
  EXPECT_EQ(ros_time::durationClamped(-2.0), ros::Duration(-2, 0));
  EXPECT_EQ(ros_time::durationClamped(kNaN), ros::Duration(0, 0));
  EXPECT_EQ(ros_time::durationClamped(1e12), ros::DURATION_MAX);
  EXPECT_EQ(ros_time::durationClamped(-1e12), ros::DURATION_MIN);
}

TEST(TimeMath, ToRosTimeNeverThrows) {
  namespace conv = ros_conversions;
  EXPECT_EQ(conv::toRosTime(0.001), ros::Time(0, 1000000));
  EXPECT_EQ(conv::toRosTime(5e9), ros::Time(0, 0));  // ros::Time(5e9) throws
  EXPECT_EQ(conv::toRosTime(kInf), ros::Time(0, 0));
  EXPECT_EQ(conv::toRosTime(4294967294.5), ros::Time(4294967294u, 500000000));
}

}  // namespace
}  // namespace sparse_nav
