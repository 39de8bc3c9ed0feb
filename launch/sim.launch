<!-- The whole stack in the 2D simulator (sim time, /clock from the Simulator):
       roslaunch sparse_nav sim.launch [world:=MAP.yaml] [places:=PLACES.yaml] [places_file:=FILE]
                 [start:=x,y,yaw] [map:=MAPFILE] [speedup:=10] [rviz:=true] [people:=3]
     Then "Move to the fridge!":
       rosservice call /planner/go_to_place Fridge
     or a move_base action goal / an rviz "2D Nav Goal". -->
<launch>
  <arg name="world" default="$(find sparse_nav)/data/worlds/flat.yaml"/>
  <arg name="places" default="$(find sparse_nav)/config/places.yaml"/>
  <!-- where ~save_place writes the places (all of them); empty: ~save_place refuses -->
  <arg name="places_file" default=""/>
  <arg name="start" default="0.7,0.8,0.0"/>
  <arg name="map" default=""/>
  <arg name="speedup" default="10.0"/>
  <!-- true: the simulated clock waits at each scan for the Slam's pose of it (benchmarks: the
       results then do not depend on the machine's load; the run takes longer when it is loaded) -->
  <arg name="lockstep" default="false"/>
  <!-- with lockstep: 0 the clock stops at each scan, 1 where the next one is due (config/simulator.yaml) -->
  <arg name="lockstep_lag" default="0"/>
  <arg name="rviz" default="true"/>
  <!-- people walking in the world (not in any map), shown in rviz as orange cylinders -->
  <arg name="people" default="0"/>
  <arg name="people_seed" default="1"/>
  <arg name="robot_radius" default="0.25"/>
  <!-- the simulated worlds' walls are 0.1 m, thinner than eps_d: ICP ignores their far faces -->
  <arg name="reject_back_faces" default="true"/>
  <!-- the maze's long corridors: their axis comes partly from the (simulated) odometry -->
  <arg name="degenerate_prior" default="0.4"/>
  <!-- true: in mapping mode the map forgets what the laser sees through (a person who stood
       still); off by default: it costs the maze's mapping tour (bench/RESULTS.md) -->
  <arg name="forget_seen_through" default="false"/>
  <!-- true: in mapping mode a new point where the map has seen free space waits until the laser
       returned from there as often (people walking by leave no wall); with forget_seen_through
       the mapping with three people leaves 0-10 points where no wall is (bench/RESULTS.md) -->
  <arg name="hold_in_free_space" default="false"/>
  <arg name="manager" default="sparse_nav_manager"/>
  <!-- the manager's worker threads (test/ros/sim_one_worker.test runs the stack on one) -->
  <arg name="manager_threads" default="4"/>

  <param name="/use_sim_time" value="true"/>
  <!-- Each nodelet's loader process and the manager exchange bond heartbeats with a 4 s wall-clock
       timeout; every process also takes /clock at speedup x 100 Hz. On a loaded machine (load 19
       on 2 cores) at 20x a bond broke and the Slam was unloaded from the running stack: every
       later goal failed (bench/RESULTS.md, session 15). In the simulator the heartbeat timeout is off (bond
       then logs "Heartbeat timeout is disabled" where it would have broken): a loader that exits
       still unloads its nodelet, one killed leaves it running in the manager. -->
  <param name="/bond_disable_heartbeat_timeout" value="true"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen">
    <param name="num_worker_threads" value="$(arg manager_threads)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="simulator"
        args="load sparse_nav/Simulator $(arg manager)" output="screen">
    <rosparam file="$(find sparse_nav)/config/simulator.yaml" command="load"/>
    <param name="world" value="$(arg world)"/>
    <param name="speedup" value="$(arg speedup)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="lockstep_lag" value="$(arg lockstep_lag)"/>
    <param name="people" value="$(arg people)"/>
    <param name="people_seed" value="$(arg people_seed)"/>
    <param name="start_x" value="$(eval float(arg('start').split(',')[0]))"/>
    <param name="start_y" value="$(eval float(arg('start').split(',')[1]))"/>
    <param name="start_yaw" value="$(eval float(arg('start').split(',')[2]))"/>
  </node>

  <include file="$(find sparse_nav)/launch/navigation.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="places" value="$(arg places)"/>
    <arg name="places_file" value="$(arg places_file)"/>
    <arg name="initial_pose" value="[$(arg start)]"/>
    <arg name="robot_radius" value="$(arg robot_radius)"/>
    <arg name="reject_back_faces" value="$(arg reject_back_faces)"/>
    <arg name="degenerate_prior" value="$(arg degenerate_prior)"/>
    <arg name="forget_seen_through" value="$(arg forget_seen_through)"/>
    <arg name="hold_in_free_space" value="$(arg hold_in_free_space)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find sparse_nav)/rviz/navigation.rviz"/>
</launch>
