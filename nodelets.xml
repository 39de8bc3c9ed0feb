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
</library>
