<library path="lib/libsparse_nav_nodelets">
  <class name="sparse_nav/LaserBridge" type="sparse_nav::LaserBridgeNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      LaserScan (laser frame) to PointCloud2 (base frame, with the laser origin as vp_x/vp_y/vp_z):
      drops invalid, out-of-range and out-of-window readings (counted), transforms with tf at the
      scan stamp, optionally de-skews with the odometry tf over the sweep.
    </description>
  </class>
  <class name="sparse_nav/Slam" type="sparse_nav::SlamNodelet" base_class_type="nodelet::Nodelet">
    <description>
      Sparse point map SLAM: registers base-frame clouds (one or several lasers) into the map,
      publishes tf map->odom, pose, trajectory, map_points and the occupancy grid; ~save_map,
      ~load_map, ~reset; mapping or localization mode.
    </description>
  </class>
  <class name="sparse_nav/Slam3d" type="sparse_nav::Slam3dNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      3D sparse point map SLAM (core::Mapper3d): registers PointCloud2 scans of a 3D lidar
      (constant velocity or tf odometry), publishes tf map->odom (or map->base_link), pose,
      trajectory, the 3D map_points and the 2D obstacle slice obstacle_points for the Planner;
      ~save_map, ~reset.
    </description>
  </class>
  <class name="sparse_nav/Planner" type="sparse_nav::PlannerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      Voronoi / convex-hull planner with A*: builds the pruned Voronoi graph of the map points,
      answers make_plan (nav_msgs/GetPlan), rviz goals and ~go_to_place, publishes plan and
      ~graph markers.
    </description>
  </class>
  <class name="sparse_nav/Simulator" type="sparse_nav::SimulatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      2D simulator for tests and demos: a map_server world, a differential-drive base driven by
      cmd_vel (limits, collisions counted), a noisy laser (scan), drifting odometry (odom, tf
      odom->base_link), ground_truth, and /clock at a configurable speed-up.
    </description>
  </class>
  <class name="sparse_nav/Controller" type="sparse_nav::ControllerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      Two-stage non-linear controller (Regulated Pure Pursuit, then the polar pose law of
      Aicardi et al. / Astolfi): follows plan or move_base action goals (via make_plan) onto the
      goal pose, publishes cmd_vel, stops for obstacles in the laser scan and replans.
    </description>
  </class>
</library>
