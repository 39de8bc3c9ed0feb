# sparse_nav/Simulator parameters (private, ~name) with their defaults. Units: m, rad, s.
# Every node of a simulated run needs /use_sim_time: true (the simulator drives /clock).

world: ""                    # map_server YAML of the world (required), e.g. $(find sparse_nav)/data/worlds/flat.yaml
unknown_is_occupied: true    # unknown (-1) cells are obstacles (else free); occupancy >= 50 is an obstacle
start_x: 0.0                 # start pose of base_frame in ground_truth_frame; must be collision-free
start_y: 0.0
start_yaw: 0.0

# Frames (REP-105)
ground_truth_frame: map      # frame of the ground_truth pose (the world's map frame)
odom_frame: odom             # odometry frame; odometry starts at the identity
base_frame: base_link
laser_frame: laser           # scan frame; static tf base_frame -> laser_frame from laser/x, y, yaw

# Time
speedup: 10.0                # sim seconds per wall second; 0 = as fast as possible
step: 0.01                   # physics step (s of sim time), also the /clock resolution
start_time: 1.0              # sim time at start (> 0: time 0 means "no clock" to roscpp)
max_steps_per_tick: 1000     # steps one timer tick may run to catch up; beyond: lag is counted and dropped
cmd_timeout: 0.5             # sim s: a cmd_vel older than this commands a stop (ramped by the base's limits)
# Lockstep (benchmarks): the clock stops at each scan until the estimate stamped with it arrives
# on `pose` (geometry_msgs/PoseWithCovarianceStamped, the Slam's), so the stack never acts on a
# pose older than a scan however loaded the machine is; the run then takes longer than speedup
# says. After lockstep_timeout wall s without an answer the clock runs free (counted, logged)
# until the next answer. With lockstep_lag 1 the clock runs on after a scan and stops where the
# next scan is due until the last one is answered: the estimate is at most one scan period old
# (as on a robot whose SLAM takes up to a scan period), and the SLAM's work overlaps the
# simulation's, so a loaded or slow machine keeps closer to speedup (bench/soak.launch).
lockstep: false
lockstep_timeout: 1.0        # wall s
lockstep_lag: 0              # scans: 0 or 1
# Doors: segments open for open_s, then closed for closed_s, repeating (shifted by phase_s);
# closed, a wall for the laser, the base and the people; a door waits while someone is in it.
doors: []                    # [x1, y1, x2, y2, open_s, closed_s, phase_s, ...] (7 numbers each)
obstacle_radius: 0.15        # m: discs placed through ~add_obstacle (geometry_msgs/PointStamped; ~remove_obstacle takes one away)
# Tests only (test/ros/fault_injection.test): the ~fault/odom_gap, ~fault/odom_jump and
# ~fault/scan_burst topics that stall or shift the odometry and speed up the laser
fault_injection: false

# Base: a disc on a differential drive; commands pass through these limits (like a motor controller)
robot_radius: 0.2
max_linear_velocity: 1.0
max_reverse_velocity: 0.5    # magnitude
max_angular_velocity: 2.0
max_linear_acceleration: 1.5
max_angular_acceleration: 4.0

# Laser
scan_rate: 10.0              # Hz of sim time (rounded to a whole number of steps)
laser:
  beams: 360
  field_of_view: 6.283185307 # rad, centred on the laser's +x; 2 pi = full circle without a duplicate beam
  range_min: 0.05
  range_max: 10.0
  noise_sigma: 0.01          # m, Gaussian range noise
  no_return: range_max       # how a beam without a return is reported: range_max or inf (REP-117)
  x: 0.1                     # mounting in base_frame
  y: 0.0
  yaw: 0.0

# Odometry: Probabilistic Robotics §5.4 motion model applied to each published increment
# (variance coefficients, as in amcl), so the drift per metre depends on odom_rate.
odom_rate: 50.0              # Hz of sim time; odom, tf odom -> base_frame and ground_truth
odom:
  alpha1: 0.002              # rotation noise from rotation
  alpha2: 0.0005             # rotation noise from translation
  alpha3: 0.002              # translation noise from translation
  alpha4: 0.0005             # translation noise from rotation

# Walking people: discs that walk between random places of the free space (never through walls),
# seen by the laser, not in any map. Contacts with them are counted apart from `collisions`, on
# ~people_contacts: [the robot drove into a person, ... who stood still, a person walked into
# the robot]; ~people shows them in rviz.
people: 0                    # how many (sim.launch people:=3)
people_seed: 1               # their places and speeds; same seed -> same walk
person:
  radius: 0.2
  min_speed: 0.3             # m/s, each person's speed is drawn from [min_speed, max_speed]
  max_speed: 1.2
  max_pause: 3.0             # s standing at each place (uniform in [0, max_pause])
  personal_space: 0.5        # m: a person waits while the robot or another person is this close ahead
  give_up_after: 4.0         # s of waiting before walking somewhere else

seed: 1                      # laser and odometry noise; same seed, same commands -> same run
