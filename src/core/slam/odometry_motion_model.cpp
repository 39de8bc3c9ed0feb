#include "sparse_nav/core/slam/odometry_motion_model.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core {

OdometryMotionNoise odometryMotionNoise(const Pose2& inc, double alpha1, double alpha2,
                                        double alpha3, double alpha4) {
  OdometryMotionNoise m;
  m.trans = std::hypot(inc.x, inc.y);
  if (m.trans > 0.01) {
    m.rot1 = std::atan2(inc.y, inc.x);
    if (std::abs(m.rot1) > M_PI / 2) m.rot1 = normalizeAngle(m.rot1 - M_PI);  // backwards
  }
  m.rot2 = normalizeAngle(inc.yaw - m.rot1);
  m.s_rot1 = alpha1 * std::abs(m.rot1) + alpha2 * m.trans;
  m.s_rot2 = alpha1 * std::abs(m.rot2) + alpha2 * m.trans;
  m.s_trans = alpha3 * m.trans + alpha4 * (std::abs(m.rot1) + std::abs(m.rot2));
  return m;
}

std::string OdometryNoiseEstimatorConfig::validate() const {
  if (!(prior_weight > 0.0) || !std::isfinite(prior_weight))
    return "odometry noise prior_weight must be > 0";
  if (!(forgetting >= 0.0 && forgetting < 1.0))
    return "odometry noise forgetting must be in [0, 1)";
  if (!(min_prior_weight > 0.0)) return "odometry noise min_prior_weight must be > 0";
  if (!(clip_sigmas >= 0.0)) return "odometry noise clip_sigmas must be >= 0";
  if (!(alpha_min >= 0.0) || !(alpha_max > alpha_min) || !std::isfinite(alpha_max))
    return "odometry noise alpha_min / alpha_max must satisfy 0 <= min < max";
  return {};
}

namespace {
// The least feature magnitude at which the prior's pseudo-residuals sit (a run that never
// turns still has a rotation scale).
constexpr double kMinScale = 1e-3;
}  // namespace

OdometryNoiseEstimator::OdometryNoiseEstimator(const OdometryNoiseAlphas& prior,
                                               const OdometryNoiseEstimatorConfig& config)
    : prior_(prior), alphas_(prior), config_(config), prior_w_(config.prior_weight) {}

void OdometryNoiseEstimator::reset() {
  alphas_ = prior_;
  rot_ = Channel();
  trans_ = Channel();
  prior_w_ = config_.prior_weight;
  samples_ = 0;
  mean_w_ = mean_rot_ = mean_trans_ = 0.0;
}

OdometryNoiseAlphas OdometryNoiseEstimator::odometryOnly(double sigma_xy, double sigma_yaw) const {
  if (samples_ == 0) return alphas_;
  const OdometryNoiseAlphas& a = alphas_;
  // The typical step's sigmas (yaw: (s_rot1 + s_rot2) / sqrt2, along the drive: s_trans).
  const double s_yaw = (a.alpha1 * mean_rot_ + 2.0 * a.alpha2 * mean_trans_) / std::sqrt(2.0);
  const double s_trans = a.alpha3 * mean_trans_ + a.alpha4 * mean_rot_;
  auto share = [](double s, double reg) {
    if (!(s > 0.0)) return 1.0;
    return std::sqrt(std::max(0.25, 1.0 - 2.0 * reg * reg / (s * s)));
  };
  const double k_rot = share(s_yaw, sigma_yaw), k_trans = share(s_trans, sigma_xy);
  return {a.alpha1 * k_rot, a.alpha2 * k_rot, a.alpha3 * k_trans, a.alpha4 * k_trans};
}

void OdometryNoiseEstimator::solve(const Channel& c, double prior0, double prior1, double scale0,
                                   double scale1, double& a0, double& a1) const {
  // Ridge towards the prior: prior_w_ pseudo-residuals at (scale0, 0) and (0, scale1).
  const double l0 = prior_w_ * scale0 * scale0, l1 = prior_w_ * scale1 * scale1;
  const double A00 = c.ff[0] + l0, A01 = c.ff[1], A11 = c.ff[2] + l1;
  const double b0 = c.fy[0] + l0 * prior0, b1 = c.fy[1] + l1 * prior1;
  const double det = A00 * A11 - A01 * A01;
  a0 = (A11 * b0 - A01 * b1) / det;
  a1 = (A00 * b1 - A01 * b0) / det;
  // Non-negative least squares for two unknowns: clamp one, solve the other alone.
  if (a0 < config_.alpha_min) {
    a0 = config_.alpha_min;
    a1 = (b1 - A01 * a0) / A11;
  } else if (a1 < config_.alpha_min) {
    a1 = config_.alpha_min;
    a0 = (b0 - A01 * a1) / A00;
  }
  a0 = std::clamp(a0, config_.alpha_min, config_.alpha_max);
  a1 = std::clamp(a1, config_.alpha_min, config_.alpha_max);
}

void OdometryNoiseEstimator::addResidual(const Pose2& increment, const Pose2& residual) {
  if (!config_.enabled || !increment.isFinite() || !residual.isFinite()) return;
  const OdometryMotionNoise m = odometryMotionNoise(increment, 0.0, 0.0, 0.0, 0.0);
  const double rot = std::abs(m.rot1) + std::abs(m.rot2);
  const double trans = m.trans;
  if (rot + trans < 1e-3) return;  // no motion, no information
  // Error along the drive (direction rot1 in the increment's frame, i.e. the prior's frame
  // rotated back by rot2).
  const double heading = -m.rot2;
  const double along = std::cos(heading) * residual.x + std::sin(heading) * residual.y;
  // E|e| = sigma sqrt(2 / pi) for a Gaussian error; the yaw's sigma is (s_rot1 + s_rot2) / sqrt2.
  double y_rot = std::sqrt(M_PI) * std::abs(normalizeAngle(residual.yaw));
  double y_trans = std::sqrt(M_PI / 2.0) * std::abs(along);
  // Robustness: a residual is counted at most clip_sigmas of the current model's sigma (a bad
  // registration is not odometry noise). For Gaussian residuals this lowers the estimate by
  // ~2 % at 2.5 sigma; noise larger than the estimate still raises it, step by step.
  if (config_.clip_sigmas > 0.0 && samples_ > 0) {
    const OdometryMotionNoise cur = odometryMotionNoise(increment, alphas_);
    const double s_rot = (cur.s_rot1 + cur.s_rot2) / std::sqrt(2.0);
    y_rot = std::min(y_rot, config_.clip_sigmas * s_rot * std::sqrt(M_PI));
    y_trans = std::min(y_trans, config_.clip_sigmas * cur.s_trans * std::sqrt(M_PI / 2.0));
  }
  const double keep = 1.0 - config_.forgetting;
  for (Channel* c : {&rot_, &trans_}) {
    for (double& v : c->ff) v *= keep;
    for (double& v : c->fy) v *= keep;
  }
  prior_w_ = std::max(config_.min_prior_weight, prior_w_ * keep);
  auto add = [](Channel& c, double f0, double f1, double y) {
    c.ff[0] += f0 * f0;
    c.ff[1] += f0 * f1;
    c.ff[2] += f1 * f1;
    c.fy[0] += f0 * y;
    c.fy[1] += f1 * y;
  };
  mean_w_ = mean_w_ * keep + 1.0;
  mean_rot_ += (rot - mean_rot_) / mean_w_;
  mean_trans_ += (trans - mean_trans_) / mean_w_;
  add(rot_, rot, 2.0 * trans, y_rot);
  add(trans_, trans, rot, y_trans);
  ++samples_;
  // The prior's pseudo-residuals sit at the run's typical step, so that prior_weight counts as
  // that many of the run's own residuals. At a fixed nominal step (0.5 m, 0.3 rad, the size of
  // a CARMEN log's steps) a robot scanning at 10 Hz, 5 cm a scan, gave each pseudo-residual
  // the weight of ~100 real ones: the loose prior then held a third of the estimate for good
  // (min_prior_weight against a memory of 1 / forgetting), the simulator's odometry came out
  // ~10x too noisy and the search window too wide (bench/RESULTS.md, 2026-12-20).
  const double rot_scale = std::max(mean_rot_, kMinScale);
  const double trans_scale = std::max(mean_trans_, kMinScale);
  solve(rot_, prior_.alpha1, prior_.alpha2, rot_scale, 2.0 * trans_scale, alphas_.alpha1,
        alphas_.alpha2);
  solve(trans_, prior_.alpha3, prior_.alpha4, trans_scale, rot_scale, alphas_.alpha3,
        alphas_.alpha4);
}

}  // namespace sparse_nav::core
