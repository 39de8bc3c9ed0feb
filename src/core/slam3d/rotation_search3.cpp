#include "sparse_nav/core/slam3d/rotation_search3.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sparse_nav/core/slam3d/voxel_filter.hpp"

namespace sparse_nav::core {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::vector<Eigen::Vector3d> rotationGrid(double radius, double step) {
  std::vector<Eigen::Vector3d> out;
  const int n = static_cast<int>(std::floor(radius / step + 1e-9));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const Eigen::Vector3d w(i * step, j * step, k * step);
        if (w.norm() <= radius + 1e-9) out.push_back(w);
      }
  return out;
}

Eigen::Matrix3d expSo3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

}  // namespace

std::string RotationSearch3Config::validate() const {
  if (!(voxel > 0.0) || !std::isfinite(voxel) || voxel > 10.0)
    return "rotation search voxel must be in (0, 10] m, got " + std::to_string(voxel);
  if (!(max_angle_deg >= 0.0) || max_angle_deg > 90.0)
    return "rotation search max_angle_deg must be in [0, 90], got " + std::to_string(max_angle_deg);
  if (!(step_deg > 0.0) || step_deg > 45.0)
    return "rotation search step_deg must be in (0, 45], got " + std::to_string(step_deg);
  if (!(max_range > 0.0)) return "rotation search max_range must be > 0";
  if (max_points < 10) return "rotation search max_points must be >= 10";
  return {};
}

std::size_t RotationSearch3::MixHash::operator()(std::uint64_t x) const {
  x ^= x >> 30;  // splitmix64's finaliser: the packed key's low bits are z only
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return static_cast<std::size_t>(x);
}

RotationSearch3::RotationSearch3(const RotationSearch3Config& config) : config_(config) {
  if (const std::string e = config.validate(); !e.empty()) throw std::invalid_argument(e);
  inv_voxel_ = 1.0 / config.voxel;
}

std::uint64_t RotationSearch3::key(const Eigen::Vector3d& p) const {
  std::uint64_t k = 0;
  for (int d = 0; d < 3; ++d) {
    const auto c = static_cast<std::int64_t>(std::floor(p[d] * inv_voxel_));
    k = (k << 21) | (static_cast<std::uint64_t>(c) & ((std::uint64_t{1} << 21) - 1));
  }
  return k;
}

void RotationSearch3::addPoints(const std::vector<Eigen::Vector3d>& world) {
  for (const Eigen::Vector3d& p : world) {
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() * inv_voxel_ > 1e6) continue;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint8_t v = dx == 0 && dy == 0 && dz == 0 ? 2 : 1;
          auto [it, inserted] =
              occupancy_.try_emplace(key(p + config_.voxel * Eigen::Vector3d(dx, dy, dz)), v);
          if (!inserted && it->second < v) it.value() = v;
        }
  }
}

double RotationSearch3::score(const std::vector<Eigen::Vector3d>& points,
                              const Eigen::Isometry3d& pose) const {
  double s = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const auto it = occupancy_.find(key(pose * p));
    if (it != occupancy_.end()) s += it->second;
  }
  return s;
}

RotationSearch3::Result RotationSearch3::search(const std::vector<Eigen::Vector3d>& points,
                                                const std::vector<Eigen::Isometry3d>& bases) const {
  Result result;
  if (bases.empty()) return result;
  result.pose = bases.front();
  result.candidates = {bases.front()};
  std::vector<Eigen::Vector3d> near;
  for (const Eigen::Vector3d& p : points)
    if (p.allFinite() && p.norm() <= config_.max_range) near.push_back(p);
  near = strideSubsample(near, config_.max_points);
  if (near.empty() || occupancy_.empty()) return result;
  const double n = static_cast<double>(near.size());
  result.base_score = result.score = score(near, bases.front()) / n;

  const auto perturbed = [](const Eigen::Isometry3d& base, const Eigen::Vector3d& w) {
    Eigen::Isometry3d t = base;
    t.linear() = base.linear() * expSo3(w);  // about the sensor, in its own frame
    return t;
  };
  const auto best_of = [&](const Eigen::Isometry3d& base, const std::vector<Eigen::Vector3d>& grid,
                           Eigen::Isometry3d& best, double& best_score) {
    for (const Eigen::Vector3d& w : grid) {
      const Eigen::Isometry3d t = perturbed(base, w);
      const double s = score(near, t) / n;
      ++result.hypotheses;
      if (s > best_score) {
        best_score = s;
        best = t;
      }
    }
  };
  const double step = config_.step_deg * kDeg;
  const std::vector<Eigen::Vector3d> coarse = rotationGrid(config_.max_angle_deg * kDeg, step);
  // A finer grid around each base's best: the coarse step alone leaves up to step/2 per axis.
  const std::vector<Eigen::Vector3d> fine = rotationGrid(step * 0.5 * std::sqrt(3.0), step / 3.0);
  std::vector<std::pair<double, Eigen::Isometry3d>> found;
  for (const Eigen::Isometry3d& base : bases) {
    Eigen::Isometry3d best = base;
    double best_score = score(near, base) / n;
    best_of(base, coarse, best, best_score);
    const Eigen::Isometry3d coarse_best = best;
    best_of(coarse_best, fine, best, best_score);
    found.emplace_back(best_score, best);
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  result.candidates.clear();
  for (const auto& f : found) result.candidates.push_back(f.second);
  result.pose = found.front().second;
  result.score = found.front().first;
  return result;
}

}  // namespace sparse_nav::core
