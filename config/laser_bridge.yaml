# sparse_nav/LaserBridge parameters (private, ~name), with their defaults. One bridge per laser;
# every bridge publishes into the same `points` topic (Slam: lasers = their number).
# A bad value refuses to start the nodelet with the parameter's name in the error.
base_frame: base_link       # frame the points are published in (tf base_frame <- laser frame
                            # at the scan stamp, full 3D: an upside-down laser is fine)
tf_timeout: 0.1             # s (wall time) to wait for tf at the scan stamp (and for de-skew's odometry)
scan:
  min_range: 0.05           # m, nearer readings are dropped (also below the scan's range_min)
  max_range: 40.0           # m, farther readings are dropped (>= the scan's range_max: no return)
# angle_min / angle_max: rad, laser frame; beams outside [angle_min, angle_max] are dropped
# (counted as out of window), e.g. to mask the robot's own body. Default: unset (no window).
# angle_min: -2.0
# angle_max: 2.0
deskew: false               # true: move each beam by its share of the base's motion over the
                            # sweep (time_increment), from tf odom_frame <- base_frame at the
                            # first and the last beam
odom_frame: odom            # odometry frame for deskew
