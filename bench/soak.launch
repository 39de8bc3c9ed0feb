<!-- One phase of the soak benchmark (bench/soak.sh): the whole stack in the Simulator (sim.launch),
     mapping (map:="") or localizing on MAP, nav_benchmark sending seeded random move_base goals
     until max_sim_duration of sim time has passed. Ends when nav_benchmark exits. -->
<launch>
  <arg name="world"/>
  <arg name="map" default=""/>
  <arg name="start"/>
  <arg name="out"/>
  <arg name="seed" default="1"/>
  <arg name="speedup" default="20.0"/>
  <!-- the clock waits for the Slam's pose of each scan: results that do not depend on the load -->
  <arg name="lockstep" default="true"/>
  <!-- 1: the clock runs on to the next scan while the Slam works on the last (its estimate at most
       one scan old), so the Slam's time overlaps the simulation's instead of adding to it -->
  <arg name="lockstep_lag" default="1"/>
  <arg name="sim_duration"/>
  <!-- goals at most this far from the robot (m, 0: anywhere): mapping explores step by step -->
  <arg name="max_goal_distance" default="0.0"/>
  <!-- goals only where the stack's map shows observed free space (mapping: what the robot has
       seen so far, the places a user could pick in rviz) -->
  <arg name="goals_on_map" default="false"/>
  <arg name="box_on_line" default="true"/>
  <arg name="people" default="3"/>
  <!-- mapping: the map forgets what the laser sees through and holds new points where it saw free
       space (Slam forget_seen_through, hold_in_free_space): people and removed boxes leave no
       walls that would put the next goals "in collision" -->
  <arg name="map_keeps_up" default="true"/>

  <include file="$(find sparse_nav)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="map" value="$(arg map)"/>
    <arg name="start" value="$(arg start)"/>
    <arg name="speedup" value="$(arg speedup)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="lockstep_lag" value="$(arg lockstep_lag)"/>
    <arg name="rviz" value="false"/>
    <arg name="people" value="$(arg people)"/>
    <arg name="people_seed" value="$(arg seed)"/>
    <arg name="forget_seen_through" value="$(arg map_keeps_up)"/>
    <arg name="hold_in_free_space" value="$(arg map_keeps_up)"/>
  </include>

  <node pkg="sparse_nav" type="nav_benchmark" name="nav_benchmark" required="true" output="screen">
    <param name="world" value="$(arg world)"/>
    <param name="out" value="$(arg out)"/>
    <param name="goals" value="1000000"/>
    <param name="max_sim_duration" value="$(arg sim_duration)"/>
    <param name="max_goal_distance" value="$(arg max_goal_distance)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="min_goal_clearance" value="0.4"/>
    <param name="box_on_line" value="$(arg box_on_line)"/>
    <param name="goals_on_map" value="$(arg goals_on_map)"/>
  </node>
</launch>
