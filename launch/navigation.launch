<!-- The navigation stack in one nodelet manager: LaserBridge -> Slam -> Planner -> Controller.
     Included by sim.launch (with the Simulator) and robot.launch (with the robot's drivers).
       map:=FILE   localization on a map file saved by ~save_map (mode localization);
                   empty: mapping (the map frame starts at initial_pose)
       places:=FILE  named places (config/places.yaml format) for ~go_to_place
       places_file:=FILE  where ~save_place writes them -->
<launch>
  <arg name="manager" default="sparse_nav_manager"/>
  <!-- the manager's worker threads (test/ros/sim_one_worker.test runs the stack on one) -->
  <arg name="manager_threads" default="4"/>
  <arg name="start_manager" default="true"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="map_frame" default="map"/>
  <arg name="map" default=""/>
  <arg name="places" default="$(find sparse_nav)/config/places.yaml"/>
  <!-- where ~save_place writes the places; empty: ~save_place refuses (pass the same file as
       places:= to keep a home's places across starts) -->
  <arg name="places_file" default=""/>
  <!-- [x, y, yaw] of the robot in the map frame at start: the first pose of a new map, or the
       pose to localize from in a loaded one -->
  <arg name="initial_pose" default="[0.0, 0.0, 0.0]"/>
  <arg name="robot_radius" default="0.25"/>
  <!-- ICP ignores the far faces of walls thinner than eps_d (0.2 m): on for the simulated worlds
       (0.1 m walls); on the real logs it is mixed (bench/RESULTS.md) -->
  <arg name="reject_back_faces" default="false"/>
  <!-- corridors: below this ICP degeneracy the position along the corridor comes partly from
       odometry (0 = off); on for the simulator's odometry, worse with the shared logs' noisy
       odometry (bench/RESULTS.md) -->
  <arg name="degenerate_prior" default="0.0"/>
  <arg name="forget_seen_through" default="false"/>
  <arg name="hold_in_free_space" default="false"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)"
        args="manager" output="screen">
    <param name="num_worker_threads" value="$(arg manager_threads)"/>
  </node>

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
    <param name="mode" value="$(eval 'mapping' if arg('map') == '' else 'localization')"/>
    <param name="map_file" value="$(arg map)"/>
    <param name="reject_back_faces" value="$(arg reject_back_faces)"/>
    <param name="degenerate_prior" value="$(arg degenerate_prior)"/>
    <param name="forget_seen_through" value="$(arg forget_seen_through)"/>
    <param name="hold_in_free_space" value="$(arg hold_in_free_space)"/>
    <rosparam param="initial_pose" subst_value="true">$(arg initial_pose)</rosparam>
  </node>

  <node pkg="nodelet" type="nodelet" name="planner" args="load sparse_nav/Planner $(arg manager)"
        output="screen">
    <rosparam file="$(find sparse_nav)/config/planner.yaml" command="load"/>
    <rosparam file="$(arg places)" command="load"/>
    <param name="places_file" value="$(arg places_file)"/>
    <param name="robot_radius" value="$(arg robot_radius)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="controller"
        args="load sparse_nav/Controller $(arg manager)" output="screen">
    <rosparam file="$(find sparse_nav)/config/controller.yaml" command="load"/>
    <param name="safety/robot_radius" value="$(arg robot_radius)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
    <remap from="clear_obstacles" to="planner/clear_obstacles"/>
    <remap from="moving_obstacles" to="planner/moving_obstacles"/>
  </node>
</launch>
