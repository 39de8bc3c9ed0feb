<library path="lib/libsparse_nav_nodelets">
  <class name="sparse_nav/LaserBridge" type="sparse_nav::LaserBridgeNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      LaserScan (laser frame) to PointCloud2 (base frame): drops invalid and out-of-window
      readings (counted), transforms with tf at the scan stamp.
    </description>
  </class>
  <class name="sparse_nav/Slam" type="sparse_nav::SlamNodelet" base_class_type="nodelet::Nodelet">
    <description>
      Sparse point map SLAM: registers base-frame clouds into the map, publishes tf map->odom,
      pose, trajectory, map_points and the occupancy grid.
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
</library>
