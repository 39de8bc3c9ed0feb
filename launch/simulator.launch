<!-- The simulator alone in a nodelet manager, in the demo flat. Every node of the run uses sim time. -->
<launch>
  <arg name="world" default="$(find sparse_nav)/data/worlds/flat.yaml"/>
  <arg name="speedup" default="10.0"/>
  <arg name="start_x" default="1.0"/>
  <arg name="start_y" default="0.8"/>
  <arg name="start_yaw" default="0.0"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="nodelet" type="nodelet" name="sim_manager" args="manager" output="screen"/>
  <node pkg="nodelet" type="nodelet" name="simulator" args="load sparse_nav/Simulator sim_manager"
        output="screen">
    <rosparam file="$(find sparse_nav)/config/simulator.yaml" command="load"/>
    <param name="world" value="$(arg world)"/>
    <param name="speedup" value="$(arg speedup)"/>
    <param name="start_x" value="$(arg start_x)"/>
    <param name="start_y" value="$(arg start_y)"/>
    <param name="start_yaw" value="$(arg start_yaw)"/>
  </node>
</launch>
