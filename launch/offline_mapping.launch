<!-- Maps a rosbag with the nodelet pipeline (slam.launch) as fast as it keeps up, then writes
     the results and exits:
       roslaunch sparse_nav offline_mapping.launch bag:=FILE out:=DIR [rviz:=true]
     bag_player (src/tools/bag_player) publishes /clock, /tf, /tf_static, odom and scan from the
     bag and waits for each scan's pose before the next one (no scan dropped; a scan without a
     result within result_timeout wall seconds is counted as dropped and reported). It gives up
     within a second when the Slam is gone (e.g. the nodelet manager died), and after
     give_up_after consecutive scans without a result (e.g. a bag without odometry needs
     use_odometry:=false). After the last scan it calls the Slam's ~optimize (optimize:=true,
     the default): the batch loop closure of the whole run, as sparse_nav_offline map runs it
     after a bag, so both give the same final trajectory. At the end it writes DIR/map (the Slam's ~save_map), DIR/map.pgm +
     DIR/map.yaml (the latched `map` grid), DIR/trajectory.tum (one line per scan, as
     sparse_nav_offline map writes it), DIR/published.tum (each scan's pose as published when it
     came), DIR/online.tum (the trajectory before ~optimize) and DIR/replay.json (scans, results, dropped, wall time,
     real-time factor, "ok" and "reason"). It is required: when it exits, roslaunch shuts
     everything down.
     Success or failure, for a script: roslaunch itself exits 0 whenever a required node ends
     (ROS 1 does not pass its exit code on), so check DIR/replay.json: "ok": true means every
     scan got its result and every file was written; on failure it holds "ok": false and the
     "reason" (bag_player removes an old replay.json at start, and exits 1). Or use
     scripts/offline_mapping.sh BAG DIR [args], which does that check and exits 0 / 1.
     Continued mapping: map_file:=A_SAVED_MAP (e.g. DIR/map of an earlier replay) continues that
     map and its record of scans (the Slam's mapping mode with map_file), so the ~optimize at the
     end covers both sessions; whole_trajectory:=true then writes every pose of the final
     trajectory (the earlier sessions' too) to DIR/trajectory.tum (bench/continue_mapping.sh). -->
<launch>
  <arg name="bag"/>
  <arg name="out"/>
  <arg name="rviz" default="false"/>
  <!-- topics in the bag (matched with or without a leading '/') -->
  <arg name="bag_scan_topic" default="scan"/>
  <arg name="bag_odom_topic" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="odom_frame" default="odom"/>
  <!-- false for a bag without odometry (the Slam then uses a constant-velocity prior) -->
  <arg name="use_odometry" default="true"/>
  <arg name="result_timeout" default="10.0"/>
  <!-- consecutive scans without a result before the replay gives up (>= 1) -->
  <arg name="give_up_after" default="5"/>
  <!-- the batch loop closure (the Slam's ~optimize) after the last scan; false: the front end's
       trajectory and map are the result -->
  <arg name="optimize" default="true"/>
  <!-- a saved map to continue ("" = a new map), and trajectory.tum with every pose of it -->
  <arg name="map_file" default=""/>
  <arg name="whole_trajectory" default="false"/>
  <!-- replay only the bag's scans [first_scan, first_scan + scan_count) (-1: to the end) -->
  <arg name="first_scan" default="0"/>
  <arg name="scan_count" default="-1"/>

  <!-- the Slam's online loop closure while the bag plays (the batch pass's rules on a worker
       thread, corrections during the run); ~optimize still runs at the end when optimize:=true -->
  <arg name="loop_closure" default="false"/>
  <!-- > 0: the bag no faster than this many times real time (a robot's pace); 0: as fast as
       the Slam answers -->
  <arg name="max_rate" default="0"/>

  <param name="/use_sim_time" value="true"/>

  <include file="$(find sparse_nav)/launch/slam.launch">
    <arg name="scan_topic" value="scan"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="use_odometry" value="$(arg use_odometry)"/>
    <arg name="map_file" value="$(arg map_file)"/>
  </include>
  <!-- After the include, so these win over config/slam.yaml: a shorter map period makes the
       final map arrive sooner after the last scan. -->
  <param name="slam/map_publish_period" value="0.5"/>
  <!-- bag_player writes trajectory.tum from the final `trajectory`: every scan's pose. -->
  <param name="slam/trajectory_max_poses" value="10000000"/>
  <param name="slam/loop_closure" value="$(arg loop_closure)"/>

  <node pkg="sparse_nav" type="bag_player" name="bag_player" required="true" output="screen">
    <param name="bag" value="$(arg bag)"/>
    <param name="out" value="$(arg out)"/>
    <param name="scan_topic" value="$(arg bag_scan_topic)"/>
    <param name="odom_topic" value="$(arg bag_odom_topic)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="use_odometry" value="$(arg use_odometry)"/>
    <param name="save_map_service" value="slam/save_map"/>
    <param if="$(arg optimize)" name="optimize_service" value="slam/optimize"/>
    <param name="result_timeout" value="$(arg result_timeout)"/>
    <param name="give_up_after" value="$(arg give_up_after)"/>
    <param name="max_rate" value="$(arg max_rate)"/>
    <param name="map_settle" value="1.5"/>
    <param name="whole_trajectory" value="$(arg whole_trajectory)"/>
    <param name="first_scan" value="$(arg first_scan)"/>
    <param name="scan_count" value="$(arg scan_count)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find sparse_nav)/rviz/slam.rviz"/>
</launch>
