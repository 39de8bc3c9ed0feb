# sparse_nav/Slam3d parameters (defaults). Load with
#   <rosparam file="$(find sparse_nav)/config/slam3d.yaml" command="load"/>
# Frames (REP-105).
map_frame: map
odom_frame: odom
base_frame: base_link
# true: the motion prior is tf odom_frame <- base_frame between two clouds (map -> odom is
# published). false: constant velocity with a rotation search (map -> base_frame is published);
# the right choice without wheel odometry (a hand-held lidar, the BALM bag).
use_odometry: true
# Wall seconds to wait for a cloud's tf (mounting, odometry) before the cloud is skipped.
tf_timeout: 0.2
# Clouds waiting while one is registered (the oldest beyond are dropped by roscpp).
queue_size: 5
# Wall seconds between two publications of map_points / obstacle_points / trajectory (when
# changed): a 3D map is tens of thousands of points.
map_publish_period: 1.0
# Seconds the map tf is future-dated by (lookups until the next cloud succeed).
transform_tolerance: 0.1
# At most this many poses in `trajectory` (evenly decimated over the run).
trajectory_max_poses: 2000
# Default directory of ~save_map (map.pcd, trajectory.tum); "" = the call must give one.
map_file: ""

# The 3D map (core/mapper3d.hpp; as sparse_nav_offline map3d).
# Minimum distance between two map points (m): the poster's eps_D.
eps_d: 0.2
# Registration input voxel (m; 0 = every point).
voxel: 0.5
# Points nearer (the robot itself) or farther than this are ignored (m).
min_range: 1.0
max_range: 100.0
# At most this many registration points per cloud (0 = all).
max_icp_points: 3000
# Coarse stage map spacing (m; 0 = none).
coarse_eps: 1.0
# Rotation search around the constant- and zero-velocity predictions (without odometry).
rotation_search: true
# A registration with fewer inliers than this fraction is rejected (the pose is the prior).
min_inlier_ratio: 0.6

# The 2D obstacle slice (obstacle_points, the Planner's sites): map points with z (map frame)
# in [min_height, max_height] projected to z = 0 and thinned to slice_eps (default eps_d). The
# map frame is where the first cloud's base_frame was: mount the lidar's base_frame on the
# floor, or shift the band by the base's height.
min_height: 0.1
max_height: 1.5
# slice_eps: 0.2
