<!-- Sparse point map SLAM on a robot: a nodelet manager with LaserBridge and Slam.
     roslaunch sparse_nav slam.launch scan_topic:=/scan base_frame:=base_link -->
<launch>
  <arg name="scan_topic" default="scan"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="map_frame" default="map"/>
  <arg name="use_odometry" default="true"/>
  <arg name="manager" default="sparse_nav_manager"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node pkg="nodelet" type="nodelet" name="laser_bridge"
        args="load sparse_nav/LaserBridge $(arg manager)" output="screen">
    <remap from="scan" to="$(arg scan_topic)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="slam" args="load sparse_nav/Slam $(arg manager)"
        output="screen">
    <rosparam file="$(find sparse_nav)/config/slam.yaml" command="load"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="use_odometry" value="$(arg use_odometry)"/>
  </node>
</launch>
