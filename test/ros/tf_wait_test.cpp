#include "sparse_nav/ros/tf_wait.hpp"

#include <gtest/gtest.h>
#include <ros/time.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>

#include <chrono>
#include <limits>

namespace sparse_nav::ros_tf {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

geometry_msgs::TransformStamped transform(const char* parent, const char* child, double t) {
  geometry_msgs::TransformStamped m;
  m.header.frame_id = parent;
  m.header.stamp = ros::Time(t);
  m.child_frame_id = child;
  m.transform.translation.x = 1.0;
  m.transform.rotation.w = 1.0;
  return m;
}

// Simulated time that does not advance (a clock held up): tf2's own timeout, in sim time, would
// never end; this one ends after its wall-clock timeout.
TEST(LookupTransformWall, EndsInWallTimeWhenTheSimClockStands) {
  ros::Time::init();
  ros::Time::setNow(ros::Time(100.0));  // sim time, frozen
  tf2_ros::Buffer buffer;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(lookupTransformWall(buffer, "map", "base_link", ros::Time(100.0), 0.2),
               tf2::TransformException);
  const double waited = secondsSince(t0);
  EXPECT_GE(waited, 0.19);
  EXPECT_LT(waited, 2.0);
}

TEST(LookupTransformWall, ReturnsAtOnceWhenTheTransformIsThere) {
  ros::Time::init();
  ros::Time::setNow(ros::Time(100.0));
  tf2_ros::Buffer buffer;
  buffer.setTransform(transform("map", "base_link", 99.0), "test");
  buffer.setTransform(transform("map", "base_link", 101.0), "test");
  const auto t0 = std::chrono::steady_clock::now();
  const auto t = lookupTransformWall(buffer, "map", "base_link", ros::Time(100.0), 5.0);
  EXPECT_LT(secondsSince(t0), 0.5);
  EXPECT_DOUBLE_EQ(t.transform.translation.x, 1.0);
  // Latest (time 0) and a bad timeout (NaN: no wait) work too.
  EXPECT_NO_THROW(lookupTransformWall(buffer, "map", "base_link", ros::Time(0), 0.0));
  EXPECT_THROW(lookupTransformWall(buffer, "map", "base_link", ros::Time(200.0),
                                   std::numeric_limits<double>::quiet_NaN()),
               tf2::TransformException);
}

}  // namespace
}  // namespace sparse_nav::ros_tf
