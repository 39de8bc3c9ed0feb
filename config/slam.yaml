# sparse_nav/Slam parameters (private, ~name), with their defaults. Load into the nodelet's
# namespace: <rosparam file="$(find sparse_nav)/config/slam.yaml" command="load"/>.
# A bad value refuses to start the nodelet with the parameter's name in the error.
# The mapper parameters are core::MapperConfig (docs/ARCHITECTURE.md, "Mapper parameters").

# --- frames, mode and timing (nodelet; ros/slam_params.hpp) ---
map_frame: map              # frame of the map, of pose and trajectory
odom_frame: odom            # odometry frame; tf odom -> base_frame is the prior. "" = none
base_frame: base_link       # robot base; the frame of the incoming `points`
use_odometry: true          # false (or odom_frame ""): constant-velocity prior, and tf
                            # map -> base_frame is published instead of map -> odom
mode: mapping               # mapping | localization (register against a loaded map, no
                            # insertion; the map comes from map_file at start or ~load_map)
map_file: ""                # default path of ~load_map (and ~save_map without map_file_out);
                            # loaded at start (a bad file refuses to start): localization
                            # localizes on it; mapping CONTINUES it when it exists (its map and
                            # record of scans: ~optimize then covers every session), else starts
                            # a new map
initial_pose: []            # [x, y, yaw] (m, rad) of the base in the map after a map load
                            # (start or ~load_map); [] = localization: the first cloud's odometry
                            # pose; continued mapping: the pose saved in the file, else (format
                            # 1, map_server map) a search of the whole map. The `initialpose`
                            # topic (rviz "2D Pose Estimate") does the same at any time.
map_file_out: ""            # mapping: the autosave and the save on shutdown write here ("" =
                            # neither); ~save_map's default path when set
autosave_period: 0.0        # s (wall), mapping: save to map_file_out this often while the map
                            # changes (0 = off; > 0 needs map_file_out); a crash or power cut
                            # loses at most this much
lasers: 1                   # LaserBridges publishing into `points`; > 1: the clouds of one
                            # instant (one per laser origin) are registered together
merge_window: 0.05          # s: clouds within this of the first of a group are one instant
map_publish_period: 1.0     # s (wall); map_points and map are published only when changed
map_resolution: 0.05        # m per cell of the published occupancy grid
tf_queue_size: 20           # clouds waiting (tf2_ros::MessageFilter) for odom -> base_frame;
                            # a cloud pushed out or older than the tf buffer is skipped, counted
transform_tolerance: 0.1    # s the published map -> odom is future-dated by
time_jump_tolerance: 1.0    # s: a stamp older than the newest by more resets the map
                            # (localization: keeps the map, restarts the odometry chain)
record_scans: true          # mapping: keep every scan (about 5 kB each) for ~optimize, the
                            # batch loop closure of the whole run; false: ~optimize refused
loop_closure: false         # mapping: online loop closure (the batch pass's rules while mapping, on
                            # a worker thread; needs record_scans); ~graph and ~corrections
max_correction_step_xy: 0.05   # m: a back-end correction moves map -> base_link by at most this
max_correction_step_yaw: 0.02  # rad  ... and this per publish (spread over the next scans)
back_end:                   # the loop closure's rules (online and ~optimize; core/batch_loop_closure.hpp)
  keyframe_distance: 0.3    # m of travel between the graph's nodes ...
  keyframe_yaw: 0.2         # ... or rad of turn
  loop_min_travel: 8.0      # m of travel between the two ends of a loop, at least
  loop_search_radius: 3.0   # m: candidates this close in the estimate (+3 % of the travel between)
  loop_node_stride: 1.0     # m of travel between keyframes that search for loops
  loop_min_score: 0.55      # correlative score (0..1) a loop's match needs
  loop_agree_chi: 2.0       # loops all within this (Mahalanobis) of the poses: no correction; 0: always
  online_corroboration: 3   # online: a correction waits for disagreeing loops from this many keyframes' searches
  online_research_moved: 0.15  # m, online: keyframes a correction moved this much search for loops again
diagnostic_period: 1.0      # s (wall) between two /diagnostics statuses ("slam: SLAM state")
diagnostic_window: 50       # scans the rejection rate and the scan rate are taken over
diagnostic_rejection_warn: 0.1  # WARN above this fraction of the window not registered
diagnostic_stale_after: 2.0 # s (ROS time) without a scan that WARNs
diagnostic_recent: 10.0     # s a dropped cloud or a caught callback exception keeps the WARN
trajectory_max_poses: 2000  # poses in the published `trajectory` Path, evenly decimated over
                            # the run (the newest always in); in localization also the poses
                            # kept in memory (the newest), so that memory stays bounded

# --- mapper (core::MapperConfig) ---
eps_d: 0.2                  # m, minimum distance between map points (the poster's eps_D)
init: correlative           # correlative | none (the poster's plain loop: prior, then ICP)
localization_only: false    # the same as mode: localization (kept for the offline tool's name)
min_points: 20              # clouds with fewer valid points are not registered
icp_subsample: 0.08         # m, voxel edge for the ICP source points
search_subsample: 0.2       # m, voxel edge for the correlative search points
normal_radius: 0.3          # m, neighbourhood for scan normals
odom_alpha1: 0.2            # odometry noise prior: rotation noise per radian of rotation
odom_alpha2: 0.2            # rotation noise per metre of translation (rad/m)
odom_alpha3: 0.2            # translation noise per metre of translation
odom_alpha4: 0.2            # translation noise per radian of rotation (m/rad)
adapt_odometry_noise: true  # estimate the alphas from the registrations as the run goes
window_sigmas: 3.0          # search window = base + sigmas * odometry-model sigma
window_xy_base: 0.1         # m
window_yaw_base: 0.035      # rad (2 deg)
window_xy_max: 0.8          # m
window_yaw_max: 3.14159     # rad (a full turn: the heading is searched as wide as the model says)
window_xy_no_odometry: 0.3  # m, fixed window without odometry
window_yaw_no_odometry: 0.25  # rad
lost_after: 3               # rejections in a row that make the pose lost (nothing inserted while lost)
relocalize: true            # when lost, search the map for the pose (branch and bound)
relocalize_global_every: 5  # lost scans between whole-map searches
relocalize_confirm: 2       # registrations that confirm a relocalization before mapping resumes
relocalize_hypothesis_scans: 3  # scans that may tell look-alike places apart (0: refuse at once)
min_inlier_ratio: 0.3       # acceptance: ICP inliers / points
max_rms_residual: 0.1       # m, acceptance: ICP RMS residual
max_correction_xy: 0.3      # m, acceptance: ICP result vs search result
max_correction_yaw: 0.1     # rad
reject_back_faces: false    # ICP ignores map points facing away (far faces of walls thinner than eps_d); sim.launch: true
degenerate_prior: 0.0       # ICP degeneracy below which the corridor axis comes partly from odometry (0 = off); sim.launch: 0.4
# The map keeps up (mapping mode): a map point the laser sees through from forget_after places
# forget_view_spacing apart leaves the map (people, opened doors). Mixed on the real logs and in
# the simulator (bench/RESULTS.md), hence off (sim.launch forget_seen_through:=true turns it on).
forget_seen_through: false
# New points where the map has seen free space wait until the laser returned from there as
# often as it saw through (people walking by leave no wall; a box that stays joins).
hold_in_free_space: false
forget_after: 3
forget_margin: 0.2           # m a beam passes beyond the point
forget_max_range: 6.0        # m
forget_min_incidence: 0.34   # |cos| between the beam and the point's normal (grazing walls are no evidence)
forget_view_spacing: 0.3     # m between the places that count
loop:                       # registration information (the pose covariance, the odometry noise estimate)
  info_effective_points: 30.0  # registration information scaled to this many points
  info_sigma_min: 0.02      # m
  info_floor_xy: 0.02       # m
  info_floor_yaw: 0.0087    # rad
field:                      # nearest-point field used by ICP and the search
  resolution: 0.05          # m
  radius: 0.6               # m, must be >= icp/max_correspondence_distance
  score_sigma: 0.12         # m
  segment_half_length: 0.0  # m: > 0 scores points with a normal as wall pieces (see bench/RESULTS.md)
free_space:                 # observed-free-space grid
  resolution: 0.1           # m
  max_ray_length: 12.0      # m
scan:
  min_range: 0.05           # m, nearer points are dropped
  max_range: 40.0           # m, farther points are dropped
icp:
  metric: point_to_line     # point_to_line | point_to_point (the poster's)
  rejection: cauchy         # cauchy | trimmed
  max_iterations: 20
  max_correspondence_distance: 0.5   # m, first iteration's gate
  min_correspondence_distance: 0.15  # m, the gate shrinks to this
  trim_ratio: 0.8           # trimmed: fraction of correspondences kept
  cauchy_scale: 0.05        # m
  convergence_translation: 0.0001  # m
  convergence_rotation: 0.0001     # rad
  prior_sigma_xy: 0.1       # m, pull towards the search result (0 disables)
  prior_sigma_yaw: 0.05     # rad
  residual_sigma: 0.03      # m
search:                     # correlative search (Olson 2009)
  coarse_yaw_step: 0.026    # rad (1.5 deg)
  fine_yaw_step: 0.0087     # rad (0.5 deg)
  coarse_candidates: 3
  translation_penalty: 0.05
  rotation_penalty: 0.05
