<?xml version="1.0"?>
<package format="2">
  <name>sparse_nav</name>
  <version>0.1.0</version>
  <description>
    Efficient 2D navigation for indoor service robots: SLAM by incremental registration of laser
    scans into a sparse point map, a Voronoi/convex-hull planner with A*, and a two-stage
    non-linear motion controller, as ROS 1 nodelets around a ROS-free core library.
  </description>
  <maintainer email="sparse-nav@example.org">sparse_nav developers</maintainer>
  <license>GPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- Core library -->
  <depend>eigen</depend>
  <depend>cgal</depend>
  <depend>robin-map</depend>
  <depend>zlib</depend>
  <depend>libpng-dev</depend>

  <!-- ROS layer: conversions, parameters, nodelets -->
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>visualization_msgs</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>move_base_msgs</depend>
  <depend>rosbag_storage</depend>
  <depend>rosgraph_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <!-- Google Benchmark (Debian: libbenchmark-dev), only for bench/*_micro.cpp: CMake skips those
       with a message when it is not found. -->
  <test_depend>benchmark</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelets.xml"/>
  </export>
</package>
