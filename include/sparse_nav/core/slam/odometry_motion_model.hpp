#pragma once
// The odometry motion model of Thrun, Burgard & Fox, "Probabilistic Robotics" (5.4): an
// odometry increment is a turn rot1, a drive trans and a turn rot2, each with a noise sigma
// proportional to the motion (alpha1..alpha4). The front end sizes its search window with it
// (Mapper::propagateCovariance, mapper_window.cpp); the batch back end weights its odometry
// edges with it.
//
// A robot's odometry is whatever it is, so the alphas are not a constant of the package:
// OdometryNoiseEstimator starts from a generic prior (OdometryNoiseAlphas' defaults, those of
// ROS amcl, not of any test data) and estimates them as the run goes, from the residuals of
// accepted registrations against their odometry priors. The mapper owns one estimator; the
// batch pass takes its final alphas (one model, one source).

#include "sparse_nav/core/common/pose2.hpp"

#include <string>

namespace sparse_nav::core {

struct OdometryMotionNoise {
  double rot1 = 0.0, trans = 0.0, rot2 = 0.0;        ///< the decomposed increment (rad, m, rad)
  double s_rot1 = 0.0, s_trans = 0.0, s_rot2 = 0.0;  ///< their sigmas
};

/// `increment` in the frame of its start. Driving backwards is a small rot1 and the same trans
/// (not a half turn); below 1 cm of translation rot1 is 0 (turning on the spot).
OdometryMotionNoise odometryMotionNoise(const Pose2& increment, double alpha1, double alpha2,
                                        double alpha3, double alpha4);

/// The model's four noise parameters. The defaults are a generic, deliberately loose prior (ROS
/// amcl's published defaults); the estimator replaces them within a few tens of scans.
struct OdometryNoiseAlphas {
  double alpha1 = 0.2;  ///< rotation noise per radian of rotation
  double alpha2 = 0.2;  ///< rotation noise per metre of translation (rad/m)
  double alpha3 = 0.2;  ///< translation noise per metre of translation
  double alpha4 = 0.2;  ///< translation noise per radian of rotation (m/rad)
};

inline OdometryMotionNoise odometryMotionNoise(const Pose2& increment,
                                               const OdometryNoiseAlphas& a) {
  return odometryMotionNoise(increment, a.alpha1, a.alpha2, a.alpha3, a.alpha4);
}

struct OdometryNoiseEstimatorConfig {
  bool enabled = true;        ///< false: the prior alphas are used as they are
  double prior_weight = 5.0;  ///< the prior counts as this many residuals ...
  double forgetting = 0.01;   ///< ... and every sample decays by this (memory ~1 / forgetting)
  double min_prior_weight = 0.5;
  double clip_sigmas = 2.5;  ///< a residual counts at most this many model sigmas (0: off)
  double alpha_min = 0.002;  ///< bounds of an estimated alpha
  double alpha_max = 1.0;
  std::string validate() const;
};

/// Online estimate of the alphas. Each residual (registered pose in the frame of its odometry
/// prior, one odometry step from a registered scan) gives the yaw error, whose sigma the model
/// puts at (s_rot1 + s_rot2) / sqrt(2), and the error along the drive, whose sigma is s_trans.
/// Their magnitudes are regressed (weighted least squares with exponential forgetting, a ridge
/// towards the prior) on the model's features: (|rot1| + |rot2|, 2 trans) for alpha1, alpha2 and
/// (trans, |rot1| + |rot2|) for alpha3, alpha4.
class OdometryNoiseEstimator {
 public:
  explicit OdometryNoiseEstimator(const OdometryNoiseAlphas& prior = OdometryNoiseAlphas(),
                                  const OdometryNoiseEstimatorConfig& config = {});
  /// `increment`: the odometry step (frame of its start); `residual`: the registered pose in the
  /// frame of the prior (prior = last registered pose * increment).
  void addResidual(const Pose2& increment, const Pose2& residual);
  const OdometryNoiseAlphas& alphas() const { return alphas_; }
  /// The odometry's own share of the estimate: a residual against a one-step prior holds the
  /// odometry error plus two registration errors (of this scan and of the previous one), so
  /// 2 sigma_reg^2 is taken off the variance of a typical step of the run (at least half the
  /// sigma is kept). For the batch pass's odometry edges, which the registrations sit beside.
  OdometryNoiseAlphas odometryOnly(double registration_sigma_xy,
                                   double registration_sigma_yaw) const;
  const OdometryNoiseAlphas& prior() const { return prior_; }
  long samples() const { return samples_; }
  OdometryMotionNoise noise(const Pose2& increment) const {
    return odometryMotionNoise(increment, alphas_);
  }
  void reset();

 private:
  struct Channel {             ///< y = a . f, weighted sums with forgetting
    double ff[3] = {0, 0, 0};  ///< f0 f0, f0 f1, f1 f1
    double fy[2] = {0, 0};
  };
  void solve(const Channel& c, double prior0, double prior1, double scale0, double scale1,
             double& a0, double& a1) const;

  OdometryNoiseAlphas prior_, alphas_;
  OdometryNoiseEstimatorConfig config_;
  Channel rot_, trans_;
  double prior_w_ = 0.0;
  long samples_ = 0;
  double mean_w_ = 0.0, mean_rot_ = 0.0, mean_trans_ = 0.0;  ///< the run's typical step
};

}  // namespace sparse_nav::core
