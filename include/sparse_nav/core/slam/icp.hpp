#pragma once
// Iterative closest point, as in the poster: minimise E(R, t) = sum_i w_i |R p_i + t - q_i|^2
// over closest-point correspondences q_i, with a closed-form rigid fit per iteration (Kabsch /
// Horn via SVD). Point-to-line (point-to-plane in 3D) is an option: it minimises the distance to
// the target's local surface, n_i . (R p_i + t - q_i), with one Gauss-Newton step per iteration
// (Chen & Medioni 1991), which converges much faster on sparse, wall-like maps.
//
// Outliers: correspondences farther than a maximum distance (which shrinks over the iterations)
// are dropped, then either the worst (1 - trim_ratio) are trimmed (Chetverikov et al. 2002) or
// a Cauchy or Huber M-estimator weights them down (Huber keeps full weight up to its scale and
// falls off as 1/r beyond: gentler than Cauchy on a good prior, used by the 3D mapper).
//
// Target is any type with
//   bool nearest(const Vector& q, double max_distance, Vector& point, Vector& normal) const;
// (normal = zero when unknown), e.g. a map adapter over SparsePointMap or NearestPointField.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace sparse_nav::core {

struct IcpConfig {
  enum class Metric { kPointToPoint, kPointToLine };
  enum class Rejection { kTrimmed, kCauchy, kHuber };
  Metric metric = Metric::kPointToLine;
  Rejection rejection = Rejection::kCauchy;
  int max_iterations = 20;
  double max_correspondence_distance = 0.5;   ///< first iteration (m)
  double min_correspondence_distance = 0.15;  ///< the distance shrinks to this (m)
  double trim_ratio = 0.8;                    ///< kTrimmed: fraction of correspondences kept
  double cauchy_scale = 0.05;                 ///< kCauchy: residual scale c (m)
  double huber_scale = 0.05;                  ///< kHuber: residual scale k (m)
  double convergence_translation = 1e-4;      ///< stop when an update moves less (m)
  double convergence_rotation = 1e-4;         ///< ... and rotates less (rad)
  /// Point-to-line only: a Gaussian prior on the displacement from the initial pose, relative to
  /// a residual of residual_sigma. It only matters in directions the scan does not constrain.
  /// 0 disables it.
  double prior_sigma_xy = 0.1;    ///< m
  double prior_sigma_yaw = 0.05;  ///< rad
  double residual_sigma = 0.03;   ///< m
  std::string validate() const {
    if (max_iterations < 1 || max_iterations > 1000)
      return "icp max_iterations must be in [1, 1000]";
    if (!(max_correspondence_distance > 0.0)) return "icp max_correspondence_distance must be > 0";
    if (!(min_correspondence_distance > 0.0) ||
        min_correspondence_distance > max_correspondence_distance)
      return "icp min_correspondence_distance must be in (0, max_correspondence_distance]";
    if (!(trim_ratio > 0.0 && trim_ratio <= 1.0)) return "icp trim_ratio must be in (0, 1]";
    if (!(cauchy_scale > 0.0)) return "icp cauchy_scale must be > 0";
    if (!(huber_scale > 0.0)) return "icp huber_scale must be > 0";
    if (!(convergence_translation > 0.0) || !(convergence_rotation > 0.0))
      return "icp convergence thresholds must be > 0";
    if (!(prior_sigma_xy >= 0.0) || !(prior_sigma_yaw >= 0.0) || !(residual_sigma > 0.0))
      return "icp prior_sigma_xy/prior_sigma_yaw must be >= 0 and residual_sigma > 0";
    return {};
  }
};

template <int D>
struct IcpResult {
  Eigen::Transform<double, D, Eigen::Isometry> transform =
      Eigen::Transform<double, D, Eigen::Isometry>::Identity();
  double rms_residual = 0.0;  ///< RMS distance of the inliers at the end (m)
  double inlier_ratio = 0.0;  ///< inliers / source points
  int inliers = 0;
  int iterations = 0;
  bool converged = false;
  /// Smallest over largest eigenvalue of the translational part of the point-to-surface normal
  /// matrix sum n n^T: near 0 when some direction is unconstrained (a corridor), 1 at best.
  double degeneracy = 0.0;
  /// Sum of J^T J of the point-to-surface residuals at the result, with the rotation taken about
  /// the transform's own origin and the translation along the target axes (unscaled: divide by
  /// the residual variance for an information matrix). Zero rows = unconstrained directions.
  Eigen::Matrix<double, D == 2 ? 3 : 6, D == 2 ? 3 : 6> hessian = Eigen::Matrix < double,
                                                        D == 2 ? 3 : 6, D == 2 ? 3 : 6 > ::Zero();
};

namespace icp_detail {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

/// Closed-form weighted rigid fit (Kabsch): the R, t minimising sum w |R p + t - q|^2.
template <int D>
Eigen::Transform<double, D, Eigen::Isometry> rigidFit(const std::vector<Vec<D>>& p,
                                                      const std::vector<Vec<D>>& q,
                                                      const std::vector<double>& w) {
  double wsum = 0.0;
  Vec<D> mp = Vec<D>::Zero(), mq = Vec<D>::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    wsum += w[i];
    mp += w[i] * p[i];
    mq += w[i] * q[i];
  }
  Eigen::Transform<double, D, Eigen::Isometry> t =
      Eigen::Transform<double, D, Eigen::Isometry>::Identity();
  if (!(wsum > 0.0)) return t;
  mp /= wsum;
  mq /= wsum;
  Eigen::Matrix<double, D, D> h = Eigen::Matrix<double, D, D>::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) h += w[i] * (p[i] - mp) * (q[i] - mq).transpose();
  Eigen::JacobiSVD<Eigen::Matrix<double, D, D>> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix<double, D, D> s = Eigen::Matrix<double, D, D>::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) s(D - 1, D - 1) = -1.0;
  const Eigen::Matrix<double, D, D> r = svd.matrixV() * s * svd.matrixU().transpose();
  t.linear() = r;
  t.translation() = mq - r * mp;
  return t;
}

/// Jacobian row of n . (R p + t - q) at the identity w.r.t. (translation, small rotation).
inline Eigen::Matrix<double, 3, 1> lineJacobian(const Vec<2>& p, const Vec<2>& n) {
  return {n.x(), n.y(), n.y() * p.x() - n.x() * p.y()};
}
inline Eigen::Matrix<double, 6, 1> lineJacobian(const Vec<3>& p, const Vec<3>& n) {
  Eigen::Matrix<double, 6, 1> j;
  j << n, p.cross(n);
  return j;
}
inline Eigen::Transform<double, 2, Eigen::Isometry> updateFromDelta(
    const Eigen::Matrix<double, 3, 1>& d) {
  Eigen::Transform<double, 2, Eigen::Isometry> t =
      Eigen::Transform<double, 2, Eigen::Isometry>::Identity();
  t.linear() = Eigen::Rotation2Dd(d[2]).toRotationMatrix();
  t.translation() = d.head<2>();
  return t;
}
inline Eigen::Transform<double, 3, Eigen::Isometry> updateFromDelta(
    const Eigen::Matrix<double, 6, 1>& d) {
  Eigen::Transform<double, 3, Eigen::Isometry> t =
      Eigen::Transform<double, 3, Eigen::Isometry>::Identity();
  const Eigen::Vector3d w = d.tail<3>();
  const double angle = w.norm();
  if (angle > 1e-12) t.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  t.translation() = d.head<3>();
  return t;
}

/// The correspondences of one iteration: each source point moved by t, its nearest target
/// point within `gate`, the target normal (zero where the residual is point-to-point) and the
/// residual's size.
template <int D>
struct Correspondences {
  std::vector<Vec<D>> ps, qs, ns;
  std::vector<double> dist;
  void reserve(std::size_t n) {
    ps.reserve(n);
    qs.reserve(n);
    ns.reserve(n);
    dist.reserve(n);
  }
  void clear() {
    ps.clear();
    qs.clear();
    ns.clear();
    dist.clear();
  }
  std::size_t size() const { return ps.size(); }
};

template <int D, typename Target>
void gather(const std::vector<Vec<D>>& source, const Target& target,
            const Eigen::Transform<double, D, Eigen::Isometry>& t, double gate,
            const IcpConfig& config, Correspondences<D>& c) {
  c.clear();
  Vec<D> q, n;
  for (const Vec<D>& s : source) {
    const Vec<D> p = t * s;
    if (!target.nearest(p, gate, q, n)) continue;
    const bool use_line = config.metric == IcpConfig::Metric::kPointToLine && n.squaredNorm() > 0.5;
    const double d = use_line ? std::abs(n.dot(p - q)) : (p - q).norm();
    c.ps.push_back(p);
    c.qs.push_back(q);
    c.ns.push_back(use_line ? n : Vec<D>::Zero());
    c.dist.push_back(d);
  }
}

/// The robust weight of each residual (trimmed, Huber or Cauchy); `sorted` is scratch space.
inline void robustWeights(const std::vector<double>& dist, const IcpConfig& config,
                          std::size_t min_kept, std::vector<double>& sorted,
                          std::vector<double>& w) {
  const std::size_t m = dist.size();
  w.assign(m, 1.0);
  if (config.rejection == IcpConfig::Rejection::kTrimmed) {
    sorted = dist;
    const std::size_t keep =
        std::max<std::size_t>(min_kept, static_cast<std::size_t>(config.trim_ratio * m));
    std::nth_element(sorted.begin(), sorted.begin() + (keep - 1), sorted.end());
    const double cut = sorted[keep - 1];
    for (std::size_t i = 0; i < m; ++i) w[i] = dist[i] <= cut ? 1.0 : 0.0;
  } else if (config.rejection == IcpConfig::Rejection::kHuber) {
    const double k = config.huber_scale;
    for (std::size_t i = 0; i < m; ++i) w[i] = dist[i] <= k ? 1.0 : k / dist[i];
  } else {
    const double c2 = config.cauchy_scale * config.cauchy_scale;
    for (std::size_t i = 0; i < m; ++i) w[i] = 1.0 / (1.0 + dist[i] * dist[i] / c2);
  }
}

/// One Gauss-Newton step on the mixed point-to-line / point-to-point residuals at the current
/// pose t, with the rotation about the current sensor origin c (well conditioned, and it makes
/// the prior a plain difference). The prior on the displacement from `initial` only matters
/// where the scan does not constrain the pose (a corridor's long axis), where it stops the
/// solution sliding away. Returns the update to apply on the left; false when the step is not
/// finite.
template <int D>
bool gaussNewtonStep(const Correspondences<D>& c, const std::vector<double>& w,
                     const Eigen::Transform<double, D, Eigen::Isometry>& t,
                     const Eigen::Transform<double, D, Eigen::Isometry>& initial,
                     const IcpConfig& config, Eigen::Transform<double, D, Eigen::Isometry>& delta) {
  using Iso = Eigen::Transform<double, D, Eigen::Isometry>;
  constexpr int P = D == 2 ? 3 : 6;
  const Vec<D> origin = t.translation();
  Eigen::Matrix<double, P, P> h = Eigen::Matrix<double, P, P>::Zero();
  Eigen::Matrix<double, P, 1> g = Eigen::Matrix<double, P, 1>::Zero();
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (w[i] <= 0.0) continue;
    const Vec<D> lever = c.ps[i] - origin;
    if (c.ns[i].squaredNorm() > 0.5) {
      const auto j = lineJacobian(lever, c.ns[i]);
      const double r = c.ns[i].dot(c.ps[i] - c.qs[i]);
      h += w[i] * j * j.transpose();
      g += w[i] * j * r;
    } else {
      // Point-to-point: one residual per axis, with the axis as the "normal".
      for (int a = 0; a < D; ++a) {
        const auto j = lineJacobian(lever, Vec<D>(Vec<D>::Unit(a)));
        const double r = c.ps[i][a] - c.qs[i][a];
        h += w[i] * j * j.transpose();
        g += w[i] * j * r;
      }
    }
  }
  if (config.prior_sigma_xy > 0.0) {
    const double wt = config.residual_sigma * config.residual_sigma /
                      (config.prior_sigma_xy * config.prior_sigma_xy);
    const Vec<D> d = origin - initial.translation();
    for (int a = 0; a < D; ++a) {
      h(a, a) += wt;
      g[a] += wt * d[a];
    }
  }
  if constexpr (D == 2) {
    if (config.prior_sigma_yaw > 0.0) {
      const double wr = config.residual_sigma * config.residual_sigma /
                        (config.prior_sigma_yaw * config.prior_sigma_yaw);
      const double dyaw = std::atan2((t.linear() * initial.linear().transpose())(1, 0),
                                     (t.linear() * initial.linear().transpose())(0, 0));
      h(2, 2) += wr;
      g[2] += wr * dyaw;
    }
  }
  h += 1e-9 * Eigen::Matrix<double, P, P>::Identity();
  const Eigen::Matrix<double, P, 1> step = -h.ldlt().solve(g);
  if (!step.allFinite()) return false;
  // delta = Trans(c + dt) * Rot * Trans(-c): rotate about the sensor origin.
  const Iso local = updateFromDelta(step);
  delta = Iso::Identity();
  delta.linear() = local.linear();
  delta.translation() = origin + local.translation() - local.linear() * origin;
  return true;
}

/// The result's quality measures at its final transform, with the tightest gate: inliers, RMS
/// residual, degeneracy and the hessian.
template <int D, typename Target>
void measureQuality(const std::vector<Vec<D>>& source, const Target& target,
                    const IcpConfig& config, IcpResult<D>& result) {
  constexpr int P = D == 2 ? 3 : 6;
  const auto& t = result.transform;
  const double gate = config.min_correspondence_distance;
  Eigen::Matrix<double, D, D> nn = Eigen::Matrix<double, D, D>::Zero();
  Eigen::Matrix<double, P, P> hess = Eigen::Matrix<double, P, P>::Zero();
  const Vec<D> origin = t.translation();
  double sq = 0.0;
  int inliers = 0, with_normal = 0;
  Vec<D> q, n;
  for (const Vec<D>& s : source) {
    const Vec<D> p = t * s;
    if (!target.nearest(p, gate, q, n)) continue;
    const bool has_n = n.squaredNorm() > 0.5;
    const double d =
        (config.metric == IcpConfig::Metric::kPointToLine && has_n) ? n.dot(p - q) : (p - q).norm();
    sq += d * d;
    ++inliers;
    if (has_n) {
      nn += n * n.transpose();
      ++with_normal;
      const auto j = lineJacobian(Vec<D>(p - origin), n);
      hess += j * j.transpose();
    } else {
      for (int a = 0; a < D; ++a) {
        const auto j = lineJacobian(Vec<D>(p - origin), Vec<D>(Vec<D>::Unit(a)));
        hess += j * j.transpose();
      }
    }
  }
  result.hessian = hess;
  result.inliers = inliers;
  result.inlier_ratio = static_cast<double>(inliers) / static_cast<double>(source.size());
  result.rms_residual = inliers > 0 ? std::sqrt(sq / inliers) : 0.0;
  if (with_normal >= D) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> es(nn);
    const double lmax = es.eigenvalues()[D - 1];
    result.degeneracy = lmax > 0.0 ? std::max(0.0, es.eigenvalues()[0]) / lmax : 0.0;
  }
}

}  // namespace icp_detail

/// Aligns `source` (points in the sensor/robot frame) to `target`, starting from `initial`
/// (source frame -> target frame). Returns the refined transform and quality measures.
template <int D, typename Target>
IcpResult<D> alignIcp(const std::vector<Eigen::Matrix<double, D, 1>>& source, const Target& target,
                      const Eigen::Transform<double, D, Eigen::Isometry>& initial,
                      const IcpConfig& config) {
  using Iso = Eigen::Transform<double, D, Eigen::Isometry>;
  constexpr int P = D == 2 ? 3 : 6;  // parameters of a rigid motion
  IcpResult<D> result;
  result.transform = initial;
  if (source.empty()) return result;

  icp_detail::Correspondences<D> c;
  c.reserve(source.size());
  std::vector<double> w, sorted;
  Iso t = initial;
  const int max_it = config.max_iterations;
  for (int it = 0; it < max_it; ++it) {
    // Correspondence gate shrinks linearly over the first half of the iterations.
    const double frac = std::min(1.0, it / std::max(1.0, 0.5 * max_it));
    const double gate =
        config.max_correspondence_distance +
        frac * (config.min_correspondence_distance - config.max_correspondence_distance);
    icp_detail::gather(source, target, t, gate, config, c);
    result.iterations = it + 1;
    if (c.size() < static_cast<std::size_t>(P)) {
      result.inliers = static_cast<int>(c.size());
      break;
    }
    icp_detail::robustWeights(c.dist, config, P, sorted, w);
    Iso delta;
    if (config.metric == IcpConfig::Metric::kPointToPoint)
      delta = icp_detail::rigidFit<D>(c.ps, c.qs, w);
    else if (!icp_detail::gaussNewtonStep(c, w, t, initial, config, delta))
      break;
    const auto before = t.translation().eval();
    t = delta * t;
    const double dt = (t.translation() - before).norm();
    double rot = 0.0;
    if constexpr (D == 2) {
      rot = std::abs(std::atan2(delta.linear()(1, 0), delta.linear()(0, 0)));
    } else {
      rot = Eigen::AngleAxisd(Eigen::Matrix3d(delta.linear())).angle();
    }
    if (dt < config.convergence_translation && rot < config.convergence_rotation) {
      result.converged = true;
      break;
    }
  }
  result.transform = t;
  icp_detail::measureQuality(source, target, config, result);
  return result;
}

}  // namespace sparse_nav::core
