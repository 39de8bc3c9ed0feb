<!-- The stack on a real robot: the laser driver and the base's odometry (tf odom -> base_link)
     run outside; this starts LaserBridge, Slam, Planner and Controller in one manager.
       roslaunch sparse_nav robot.launch scan_topic:=/scan base_frame:=base_link
                 odom_frame:=odom [map:=MAPFILE initial_pose:="[x, y, yaw]"] [rviz:=true]
     The controller publishes cmd_vel (remap cmd_vel_topic to the base's input). -->
<launch>
  <arg name="scan_topic" default="scan"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="map_frame" default="map"/>
  <arg name="cmd_vel_topic" default="cmd_vel"/>
  <arg name="map" default=""/>
  <arg name="initial_pose" default="[0.0, 0.0, 0.0]"/>
  <arg name="places" default="$(find sparse_nav)/config/places.yaml"/>
  <!-- where ~save_place writes the places (all of them); empty: ~save_place refuses -->
  <arg name="places_file" default=""/>
  <arg name="robot_radius" default="0.25"/>
  <!-- true: ICP ignores far faces of walls thinner than eps_d (see navigation.launch) -->
  <arg name="reject_back_faces" default="false"/>
  <!-- > 0: along corridors trust odometry (see navigation.launch) -->
  <arg name="degenerate_prior" default="0.0"/>
  <arg name="rviz" default="false"/>

  <remap from="cmd_vel" to="$(arg cmd_vel_topic)"/>
  <include file="$(find sparse_nav)/launch/navigation.launch">
    <arg name="scan_topic" value="$(arg scan_topic)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="initial_pose" value="$(arg initial_pose)"/>
    <arg name="places" value="$(arg places)"/>
    <arg name="places_file" value="$(arg places_file)"/>
    <arg name="robot_radius" value="$(arg robot_radius)"/>
    <arg name="reject_back_faces" value="$(arg reject_back_faces)"/>
    <arg name="degenerate_prior" value="$(arg degenerate_prior)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find sparse_nav)/rviz/navigation.rviz"/>
</launch>
