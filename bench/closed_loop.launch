<!-- One run of the closed-loop benchmark (bench/closed_loop.sh): the whole stack in the
     Simulator, localizing on MAP (built by `sparse_nav_offline simmap` on the same world), and
     nav_benchmark sending GOALS random move_base goals. Ends when nav_benchmark exits. -->
<launch>
  <arg name="world"/>
  <arg name="map"/>
  <arg name="start"/>
  <arg name="out"/>
  <arg name="goals" default="50"/>
  <arg name="seed" default="1"/>
  <arg name="speedup" default="20.0"/>
  <!-- the clock waits for the Slam's pose of each scan: results that do not depend on the load -->
  <arg name="lockstep" default="true"/>
  <arg name="robot_radius" default="0.25"/>
  <!-- true: a box the map does not know on the straight line to each goal (nav_benchmark) -->
  <arg name="box_on_line" default="false"/>
  <arg name="people" default="0"/>

  <include file="$(find sparse_nav)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start" value="$(arg start)"/>
    <arg name="speedup" value="$(arg speedup)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="rviz" value="false"/>
    <arg name="robot_radius" value="$(arg robot_radius)"/>
    <arg name="people" value="$(arg people)"/>
    <arg name="people_seed" value="$(arg seed)"/>
  </include>

  <node pkg="sparse_nav" type="nav_benchmark" name="nav_benchmark" required="true" output="screen">
    <param name="world" value="$(arg world)"/>
    <param name="out" value="$(arg out)"/>
    <param name="goals" value="$(arg goals)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="robot_radius" value="$(arg robot_radius)"/>
    <!-- goals this far from the walls: the planner keeps robot_radius + safety_margin -->
    <param name="min_goal_clearance" value="0.4"/>
    <param name="box_on_line" value="$(arg box_on_line)"/>
  </node>
</launch>
