# sparse_nav/Planner parameters (defaults). Load with
#   <rosparam file="$(find sparse_nav)/config/planner.yaml" command="load"/>
# Places: <rosparam file="$(find sparse_nav)/config/places.yaml" command="load"/> (a `places:`
# dictionary NAME: [x, y, yaw] in the map frame, m and rad).

# Robot footprint radius (m). A Voronoi edge is kept when its clearance (exact distance to the
# nearest map point, minimised along the edge) is >= robot_radius + safety_margin; this is the
# poster's "gap narrower than the robot's width" test (a gap of width w gives clearance w / 2).
robot_radius: 0.25
# Extra clearance demanded of graph edges (m); start, goal and their connecting segments need
# robot_radius only, so a robot standing close to a wall can still leave it. 0.15 m: the
# controller's pure pursuit cuts corners of the shortcut path by up to ~0.1 m at its lookahead.
safety_margin: 0.15
# Where no route keeps safety_margin (a 0.85 m corridor leaves 2.5 cm over the 0.40 m demanded,
# and a sparse map's wall noise can take that), the plan is made again on a graph built with
# this margin (m, in [0, safety_margin]; equal to safety_margin: no second try). Wide ways win
# whenever they exist; a narrow one is used only when it is the only way (logged as a warning).
narrow_safety_margin: 0.05
# Free-space samples along edges and segments (m), <= the map's resolution.
free_sample_step: 0.05
# Start and goal join the nearest graph edge of their free region (the triangles they reach
# through gaps the robot fits through) reachable by a collision-free straight segment, at any
# distance, trying at most max_connection_candidates edges (nearest first).
# max_connection_distance (m) caps the joining segment's length; 0 = no cap.
max_connection_distance: 0.0
max_connection_candidates: 200
# Shortcutting of the graph path, keeping the clearance bound: the taut path through the
# Delaunay edges the route crosses (funnel algorithm), or where that fails the densified greedy
# line of sight plus string pulling.
shortcut: true
# Extra clearance of shortcut segments (m) beyond robot_radius + safety_margin: a pulled path
# runs along its bound round corners, and a sparse map's corner (a door jamb) can lie up to
# eps_d beyond its last map point. Where the bound cannot be kept (doors) the path stays on the
# graph's medial axis.
shortcut_margin: 0.1
# Sweeps of string pulling after the greedy shortcut (0: greedy only); only used where the
# funnel fails.
shortcut_pull_sweeps: 3
# Alternative routes shortcut as well (the shortest result wins): A* again with the edges of the
# routes before made alternative_penalty (>= 1) times longer. The graph's shortest route is not
# always the shortest once pulled taut (a block passed on its far side).
shortcut_alternatives: 1
alternative_penalty: 1.5

map_frame: map
base_frame: base_link
# Sites of the Voronoi diagram: map_points (the SLAM's sparse points), occupancy (occupied cells
# of `map` that touch free space, for map_server maps), or auto (map_points once any arrived).
sites: auto
# Plan only through cells the `map` grid shows free; without a grid the planner waits for one.
require_observed_free: true
# Wall-time period (s) of the check for a changed map; the graph is rebuilt then, off the lock.
rebuild_period: 0.5
# How long to wait for the robot pose / a goal frame's tf (s, wall time: a wait in sim time can
# stall a manager that also runs the Simulator, ros/tf_wait.hpp).
tf_timeout: 0.2
# At most this many pruned edges are drawn in ~graph (0: none).
max_pruned_markers: 20000

# Live obstacles: returns on `points` (LaserBridge) that the map does not explain, planned round
# (core/planner/live_obstacles.hpp, core/planner/live_obstacle_planner.hpp). Published on ~obstacles; cleared by
# ~clear_obstacles.
live_obstacles:
  enabled: true
  # A return farther than this from every map point is an obstacle (m): above half the sparse
  # map's point spacing along a wall (eps_d / 2) plus the localization error.
  unexplained_margin: 0.25
  # Only returns this close to the laser (m).
  max_range: 4.0
  # An obstacle not seen for this long is dropped (s); one the laser sees through, at once.
  persistence: 2.0
  # One obstacle point per cell of this size (m).
  cell: 0.05
  # A beam clears an obstacle it passes at least this much short of its own return (m).
  see_through_margin: 0.1
  # Moving (published on ~moving_obstacles; the Controller slows down near them): an obstacle
  # first seen within moving_age (s) near (moving_radius, m) a place the laser just saw through.
  moving_age: 1.0
  moving_radius: 0.6
  # Planning round them: a window of the map round the obstacles and the robot, grown by
  # window_margin (m), planned to where the map route leaves it shrunk by exit_margin (m); a
  # window path longer than detour_factor x the map route also tries the map's other ways.
  window_margin: 2.0
  exit_margin: 0.75
  frame_step: 0.2
  detour_factor: 1.3
  # No way round them (or one stands on the goal): the map route through them, so the Controller
  # stops in front, waits (a person walks on), tries its recoveries and aborts "blocked" only
  # after blocked_timeout. false: make_plan fails at once.
  through_when_blocked: true
