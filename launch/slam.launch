<!-- Sparse point map SLAM on a robot: a nodelet manager with LaserBridge and Slam.
     roslaunch sparse_nav slam.launch scan_topic:=/scan base_frame:=base_link
     Localization in a saved map:
     roslaunch sparse_nav slam.launch mode:=localization map_file:=$HOME/maps/flat.snavmap
     More lasers: add one LaserBridge per laser (its own scan remap, same `points`) and set the
     Slam parameter lasers to their number (config/slam.yaml). -->
<launch>
  <arg name="scan_topic" default="scan"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="map_frame" default="map"/>
  <arg name="use_odometry" default="true"/>
  <arg name="mode" default="mapping"/>          <!-- mapping | localization -->
  <arg name="map_file" default=""/>             <!-- ~save_map / ~load_map default path -->
  <arg name="deskew" default="false"/>          <!-- de-skew scans with the odometry tf -->
  <arg name="manager" default="sparse_nav_manager"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <node pkg="nodelet" type="nodelet" name="laser_bridge"
        args="load sparse_nav/LaserBridge $(arg manager)" output="screen">
    <remap from="scan" to="$(arg scan_topic)"/>
    <rosparam file="$(find sparse_nav)/config/laser_bridge.yaml" command="load"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="deskew" value="$(arg deskew)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="slam" args="load sparse_nav/Slam $(arg manager)"
        output="screen">
    <rosparam file="$(find sparse_nav)/config/slam.yaml" command="load"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="use_odometry" value="$(arg use_odometry)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="map_file" value="$(arg map_file)"/>
  </node>
</launch>
