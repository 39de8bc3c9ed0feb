# sparse_nav/Controller parameters (defaults). Units: m, rad, s (REP-103).
# Load with <rosparam file="$(find sparse_nav)/config/controller.yaml" command="load"/>.
map_frame: map
base_frame: base_link
control_rate: 20.0     # Hz, cmd_vel rate (ROS time: follows /clock in simulation)
pose_timeout: 0.5      # s: a map -> base_link tf older than this is stale: stop, keep the goal
scan_timeout: 0.5      # s: no scan for this long with a goal: stop (0: no check)
plan_timeout: 5.0      # s (wall time) to wait for make_plan and for tf of a goal's frame
max_plan_age: 0.0      # s: refuse a `plan` older than this when it arrives (0: accept any)
use_scan: true         # laser safety stop

# Stage 1: Regulated Pure Pursuit (Macenski et al. 2023).
follower:
  desired_linear_velocity: 0.5
  lookahead_time: 1.5
  min_lookahead: 0.3
  max_lookahead: 0.6            # 0.9 m cut the corner of the flat's 0.8 m kitchen door
  regulated_min_radius: 0.9      # slow down on curvature radii below this
  clearance_distance: 0.5        # slow down when the nearest laser return is nearer
  clearance_gain: 1.0
  approach_distance: 0.6         # slow down over the last metres of the path
  min_approach_velocity: 0.05
  min_regulated_velocity: 0.1
  rotate_to_heading_angle: 0.785 # turn in place when the carrot is further off the heading
  rotate_gain: 1.5
  progress_search_distance: 2.0
  max_chord_deviation: 0.05      # shorten the lookahead where its chord cuts a bend by more (0: off)
  min_chord_lookahead: 0.15

# Stage 2: the polar law of Aicardi et al. 1995 / Astolfi 1999: v = k_rho rho,
# w = k_alpha alpha + k_beta beta. Refused at start unless k_rho > 0, k_beta < 0,
# k_alpha - k_rho > 0 (and, with require_strong_stability, k_alpha + 5/3 k_beta - 2/pi k_rho > 0).
regulator:
  k_rho: 1.0
  k_alpha: 2.7
  k_beta: -0.5
  require_strong_stability: true
  allow_reverse: true

# Always respected by every published command, also on the stage switch and on stops.
limits:
  max_linear_velocity: 0.5
  max_reverse_velocity: 0.2
  max_angular_velocity: 1.5
  max_linear_acceleration: 0.8   # also the braking deceleration of the safety check
  max_angular_acceleration: 3.0

switch_in_distance: 0.5    # enter stage 2 nearer than this to the goal
switch_out_distance: 0.8   # back to stage 1 further than this (hysteresis)
xy_tolerance: 0.10
yaw_tolerance: 0.0872664626   # 5 deg
position_reached_fraction: 0.25  # regulate to 2.5 cm: the map and the localization take some of the 0.10 m
yaw_reached_fraction: 0.5
rotate_gain: 1.5

# Laser safety stop: a return in the braking corridor (footprint width; robot_radius + the
# braking distance v^2 / (2 a) + stop_margin ahead) stops the robot and asks for a new plan.
safety:
  robot_radius: 0.25
  footprint_margin: 0.0       # the planner already keeps robot_radius + its safety_margin
  stop_margin: 0.10
  min_check_distance: 0.10

# Goal supervision: abort without progress, or when blocked for too long.
supervisor:
  progress_timeout: 20.0
  progress_epsilon: 0.05
  yaw_weight: 0.5
  blocked_timeout: 10.0         # s blocked, with the recoveries below used up -> abort "blocked"
  replan_period: 1.0

# Recovery behaviours while blocked, in this order, each followed by a replan; each is reported
# on ~status and in the log. 0 (false) turns one off.
recovery:
  wait_time: 2.0          # s waiting first (a person walks on), and between behaviours
  backup_distance: 0.30   # m backed up, only along the trail just driven and while no laser
                          # return is in the corridor behind
  backup_speed: 0.10      # m/s (<= limits/max_reverse_velocity)
  rotate_angle: 6.283     # rad turned in place to re-see (a full turn: any laser's field of view)
  rotate_speed: 0.8       # rad/s (<= limits/max_angular_velocity)
  clear_obstacles: true   # ask the planner to forget its live obstacles (clear_obstacles service)
  reset_after: 5.0        # s of unblocked driving after which the ladder starts again

# Near people, slower: while an obstacle the planner saw move (its ~moving_obstacles, remapped
# to moving_obstacles) is within `distance` of the robot, at most max_speed.
caution:
  distance: 1.5           # m (0: never slow down)
  max_speed: 0.25         # m/s
  timeout: 1.0            # s: moving obstacles older than this are forgotten
