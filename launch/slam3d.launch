<!-- 3D sparse point map SLAM (sparse_nav/Slam3d) with the Planner on its 2D obstacle slice, in
     one nodelet manager; rviz with rviz/slam3d.rviz.
     Live, a 3D lidar on a robot (tf base_link -> the cloud's frame from the robot's URDF, tf
     odom -> base_link from its odometry):
       roslaunch sparse_nav slam3d.launch cloud_topic:=/velodyne_points
     A bag of PointCloud2 (e.g. pcd_to_bag's; played with rosbag play -\-clock, sim time), a
     hand-held sensor without odometry and without a base (the sensor is the base):
       roslaunch sparse_nav slam3d.launch bag:=/tmp/balm.bag base_frame:=lidar use_odometry:=false
     The map frame is where base_frame was at the first cloud; min_height / max_height (the
     obstacle slice) are heights in that frame. -->
<launch>
  <arg name="cloud_topic" default="cloud"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="map_frame" default="map"/>
  <arg name="use_odometry" default="true"/>
  <arg name="eps_d" default="0.2"/>
  <arg name="min_height" default="0.1"/>
  <arg name="max_height" default="1.5"/>
  <arg name="map_file" default=""/>        <!-- ~save_map default directory -->
  <arg name="bag" default=""/>             <!-- empty: live -->
  <arg name="rate" default="1.0"/>         <!-- bag replay speed -->
  <arg name="planner" default="true"/>
  <arg name="rviz" default="true"/>
  <arg name="manager" default="sparse_nav_manager"/>

  <param name="use_sim_time" value="true" if="$(eval bag != '')"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node pkg="nodelet" type="nodelet" name="slam3d" args="load sparse_nav/Slam3d $(arg manager)"
        output="screen">
    <rosparam file="$(find sparse_nav)/config/slam3d.yaml" command="load"/>
    <remap from="cloud" to="$(arg cloud_topic)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="use_odometry" value="$(arg use_odometry)"/>
    <param name="eps_d" value="$(arg eps_d)"/>
    <param name="min_height" value="$(arg min_height)"/>
    <param name="max_height" value="$(arg max_height)"/>
    <param name="map_file" value="$(arg map_file)"/>
  </node>

  <!-- The Planner's sites are the obstacle slice (2D, z = 0); a 3D map has no occupancy grid,
       so it plans without the observed-free test. -->
  <node pkg="nodelet" type="nodelet" name="planner" args="load sparse_nav/Planner $(arg manager)"
        output="screen" if="$(arg planner)">
    <rosparam file="$(find sparse_nav)/config/planner.yaml" command="load"/>
    <remap from="map_points" to="obstacle_points"/>
    <param name="sites" value="map_points"/>
    <param name="require_observed_free" value="false"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>

  <node pkg="rosbag" type="play" name="player" args="--clock -q -d 3 -r $(arg rate) $(arg bag)"
        output="screen" if="$(eval bag != '')">
    <remap from="cloud" to="$(arg cloud_topic)"/>
  </node>

  <node pkg="rviz" type="rviz" name="rviz" args="-d $(find sparse_nav)/rviz/slam3d.rviz"
        if="$(arg rviz)"/>
</launch>
