#pragma once
// The odometry motion model of Thrun, Burgard & Fox, "Probabilistic Robotics" (5.4): an
// odometry increment is a turn rot1, a drive trans and a turn rot2, each with a noise sigma
// proportional to the motion (alpha1..alpha4). The front end sizes its search window with it
// (Mapper::windowFor); the batch back end weights its odometry edges with it.

#include "sparse_nav/core/pose2.hpp"

namespace sparse_nav::core {

struct OdometryMotionNoise {
  double rot1 = 0.0, trans = 0.0, rot2 = 0.0;        ///< the decomposed increment (rad, m, rad)
  double s_rot1 = 0.0, s_trans = 0.0, s_rot2 = 0.0;  ///< their sigmas
};

/// `increment` in the frame of its start. Driving backwards is a small rot1 and the same trans
/// (not a half turn); below 1 cm of translation rot1 is 0 (turning on the spot).
OdometryMotionNoise odometryMotionNoise(const Pose2& increment, double alpha1, double alpha2,
                                        double alpha3, double alpha4);

}  // namespace sparse_nav::core
