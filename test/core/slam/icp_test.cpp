#include "sparse_nav/core/slam/icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;
using Iso = Eigen::Isometry2d;

struct Segment {
  Vec a, b;
};

/// A 6 x 4 m room with two oblique walls and a rotated box: structured in every direction.
std::vector<Segment> structuredScene() {
  std::vector<Segment> s = {
      {{0, 0}, {6, 0}}, {{6, 0}, {6, 4}},         {{6, 4}, {0, 4}},
      {{0, 4}, {0, 0}}, {{1.0, 1.0}, {2.5, 2.2}}, {{4.0, 0.8}, {4.8, 2.5}},
  };
  const Vec c(3.0, 3.0);
  const Eigen::Rotation2Dd r(0.35);
  const Vec corners[4] = {c + r * Vec(-0.3, -0.3), c + r * Vec(0.3, -0.3), c + r * Vec(0.3, 0.3),
                          c + r * Vec(-0.3, 0.3)};
  for (int i = 0; i < 4; ++i) s.push_back({corners[i], corners[(i + 1) % 4]});
  return s;
}

struct Sampled {
  std::vector<Vec> points, normals;
};

/// Points every `step` along each segment, starting at `offset` * step, with the wall normal.
Sampled sample(const std::vector<Segment>& segs, double step, double offset) {
  Sampled out;
  for (const auto& s : segs) {
    const Vec d = s.b - s.a;
    const double len = d.norm();
    const Vec u = d / len;
    const Vec n(-u.y(), u.x());
    for (double t = offset * step; t <= len; t += step) {
      out.points.push_back(s.a + t * u);
      out.normals.push_back(n);
    }
  }
  return out;
}

/// ICP target over a SparsePointMap (exact nearest within max_distance).
struct MapTarget {
  SparsePointMap2 map;
  explicit MapTarget(const Sampled& s, bool with_normals = true)
      : map(SparsePointMap2::Config{0.035}) {
    for (std::size_t i = 0; i < s.points.size(); ++i)
      map.insert(s.points[i], s.points[i], with_normals ? s.normals[i] : Vec::Zero(), 0);
  }
  bool nearest(const Vec& q, double max_distance, Vec& point, Vec& normal) const {
    const auto nb = map.nearest(q, max_distance);
    if (!nb) return false;
    point = map.point(nb->index).position;
    normal = map.point(nb->index).normal;
    return true;
  }
};

Iso iso(double x, double y, double yaw) {
  Iso t = Iso::Identity();
  t.linear() = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  t.translation() = Vec(x, y);
  return t;
}

double yawOf(const Iso& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

struct SourceOptions {
  double noise = 0.01;
  double outlier_fraction = 0.2;  ///< of the final source size
  double max_x = 4.2;             ///< partial overlap: the source sees only x < max_x
  std::uint32_t seed = 1;
};

/// Source points in the sensor frame: scene points (sampled elsewhere than the target) seen
/// from `truth` (sensor -> scene), with noise, outliers and partial overlap.
std::vector<Vec> makeSource(const std::vector<Segment>& scene, const Iso& truth,
                            const SourceOptions& o, int* inlier_count = nullptr) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise);
  std::uniform_real_distribution<double> ux(-0.5, 6.5), uy(-0.5, 4.5);
  std::vector<Vec> world;
  for (const Vec& p : sample(scene, 0.03, 0.37).points)
    if (p.x() < o.max_x) world.push_back(p + Vec(noise(rng), noise(rng)));
  const int inliers = static_cast<int>(world.size());
  if (inlier_count) *inlier_count = inliers;
  const int outliers =
      static_cast<int>(std::lround(o.outlier_fraction / (1.0 - o.outlier_fraction) * inliers));
  std::vector<Vec> all;
  // Interleave outliers among the inliers (order must not matter, but do not make it easy).
  std::uniform_int_distribution<int> where(0, inliers);
  std::vector<Vec> extra;
  for (int i = 0; i < outliers; ++i) extra.emplace_back(ux(rng), uy(rng));
  all = world;
  for (const Vec& e : extra) all.insert(all.begin() + where(rng) % (all.size() + 1), e);
  const Iso inv = truth.inverse();
  for (Vec& p : all) p = inv * p;
  return all;
}

struct Case {
  IcpConfig::Metric metric;
  IcpConfig::Rejection rejection;
  double tol_xy, tol_yaw_deg;
};

TEST(Icp, RecoversKnownTransformsWithNoiseOutliersAndPartialOverlap) {
  const auto scene = structuredScene();
  const MapTarget target(sample(scene, 0.04, 0.0));
  const Case cases[] = {
      {IcpConfig::Metric::kPointToLine, IcpConfig::Rejection::kCauchy, 0.01, 0.2},
      {IcpConfig::Metric::kPointToLine, IcpConfig::Rejection::kTrimmed, 0.01, 0.2},
      {IcpConfig::Metric::kPointToPoint, IcpConfig::Rejection::kCauchy, 0.03, 1.0},
      {IcpConfig::Metric::kPointToPoint, IcpConfig::Rejection::kTrimmed, 0.03, 1.0},
  };
  const double truths[][3] = {
      {0.15, -0.10, 4.0}, {-0.12, 0.08, -3.0}, {0.20, 0.0, 5.0}, {0.0, -0.18, -4.5}};
  for (const Case& c : cases) {
    IcpConfig cfg;
    cfg.metric = c.metric;
    cfg.rejection = c.rejection;
    if (c.metric == IcpConfig::Metric::kPointToPoint) cfg.max_iterations = 60;
    ASSERT_TRUE(cfg.validate().empty());
    std::uint32_t seed = 10;
    for (const auto& tr : truths) {
      const Iso truth = iso(tr[0], tr[1], tr[2] * M_PI / 180.0);
      SourceOptions o;
      o.seed = seed++;
      int inliers = 0;
      const auto source = makeSource(scene, truth, o, &inliers);
      const IcpResult<2> r = alignIcp<2>(source, target, Iso::Identity(), cfg);
      const std::string what =
          std::string(c.metric == IcpConfig::Metric::kPointToLine ? "point-to-line"
                                                                  : "point-to-point") +
          (c.rejection == IcpConfig::Rejection::kCauchy ? " cauchy" : " trimmed") + " truth " +
          std::to_string(tr[0]) + "," + std::to_string(tr[1]) + "," + std::to_string(tr[2]);
      const Vec dt = r.transform.translation() - truth.translation();
      const double dyaw = std::abs(normalizeAngle(yawOf(r.transform) - yawOf(truth)));
      if (std::getenv("ICP_TEST_VERBOSE"))
        std::printf("%s: err %.4f m %.3f deg it %d inl %.3f (true %.3f) rms %.4f deg %.2f\n",
                    what.c_str(), dt.norm(), dyaw * 180 / M_PI, r.iterations, r.inlier_ratio,
                    static_cast<double>(inliers) / source.size(), r.rms_residual, r.degeneracy);
      EXPECT_LT(dt.norm(), c.tol_xy) << what;
      EXPECT_LT(dyaw * 180.0 / M_PI, c.tol_yaw_deg) << what;
      EXPECT_LE(r.iterations, cfg.max_iterations) << what;
      EXPECT_GE(r.iterations, 1) << what;
      // Inliers: the true points plus outliers that happen to fall near a wall.
      const double true_ratio = static_cast<double>(inliers) / source.size();
      EXPECT_GE(r.inlier_ratio, true_ratio - 0.02) << what;
      EXPECT_LT(r.inlier_ratio, true_ratio + 0.12) << what;
      EXPECT_EQ(r.inliers, static_cast<int>(std::lround(r.inlier_ratio * source.size()))) << what;
      // Residual: noise (1 cm) plus the few near-wall outliers; never zero.
      EXPECT_GT(r.rms_residual, 0.005) << what;
      EXPECT_LT(r.rms_residual, 0.045) << what;
      EXPECT_GT(r.degeneracy, 0.3) << what;
    }
  }
}

TEST(Icp, CleanCaseConvergesWithTinyResidual) {
  const auto scene = structuredScene();
  const MapTarget target(sample(scene, 0.04, 0.0));
  SourceOptions o;
  o.noise = 1e-9;
  o.outlier_fraction = 0.0;
  o.max_x = 100.0;
  const Iso truth = iso(0.03, -0.02, 0.01);
  const auto source = makeSource(scene, truth, o);
  IcpConfig cfg;  // point-to-line, Cauchy
  const IcpResult<2> r = alignIcp<2>(source, target, Iso::Identity(), cfg);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, cfg.max_iterations);
  EXPECT_LT((r.transform.translation() - truth.translation()).norm(), 1e-3);
  EXPECT_LT(std::abs(yawOf(r.transform) - 0.01), 1e-4);
  EXPECT_LT(r.rms_residual, 3e-3);  // corners: a point may match the other wall
  EXPECT_GT(r.inlier_ratio, 0.99);
  EXPECT_LE(r.inlier_ratio, 1.0);
}

TEST(Icp, IterationCapIsRespected) {
  const auto scene = structuredScene();
  const MapTarget target(sample(scene, 0.04, 0.0));
  SourceOptions o;
  const auto source = makeSource(scene, iso(0.2, 0.1, 0.08), o);
  for (const IcpConfig::Metric m :
       {IcpConfig::Metric::kPointToLine, IcpConfig::Metric::kPointToPoint}) {
    for (const int cap : {1, 2, 3, 7}) {
      IcpConfig cfg;
      cfg.metric = m;
      cfg.max_iterations = cap;
      cfg.convergence_translation = 1e-12;  // never converges early
      cfg.convergence_rotation = 1e-12;
      const IcpResult<2> r = alignIcp<2>(source, target, Iso::Identity(), cfg);
      EXPECT_LE(r.iterations, cap);
      EXPECT_EQ(r.iterations, cap);  // with this much to correct, every iteration runs
      EXPECT_FALSE(r.converged);
    }
  }
}

TEST(Icp, NoCorrespondencesKeepsTheInitialTransform) {
  const auto scene = structuredScene();
  const MapTarget target(sample(scene, 0.04, 0.0));
  const Iso initial = iso(50.0, 50.0, 0.3);  // far from everything
  SourceOptions o;
  const auto source = makeSource(scene, Iso::Identity(), o);
  const IcpResult<2> r = alignIcp<2>(source, target, initial, IcpConfig());
  EXPECT_TRUE(r.transform.isApprox(initial));
  EXPECT_EQ(r.inliers, 0);
  EXPECT_EQ(r.inlier_ratio, 0.0);
  EXPECT_FALSE(r.converged);
  const IcpResult<2> e = alignIcp<2>(std::vector<Vec>{}, target, initial, IcpConfig());
  EXPECT_TRUE(e.transform.isApprox(initial));
  EXPECT_EQ(e.iterations, 0);
}

/// Source = the scene points with |x - 0| < half (corridor) or all (room), seen from `truth`.
double degeneracyOf(const std::vector<Segment>& scene, const Iso& truth, double max_abs_x) {
  const MapTarget target(sample(scene, 0.04, 0.0));
  std::vector<Vec> source;
  const Iso inv = truth.inverse();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (const Vec& p : sample(scene, 0.05, 0.5).points)
    if (std::abs(p.x()) < max_abs_x) source.push_back(inv * (p + Vec(noise(rng), noise(rng))));
  const IcpResult<2> r = alignIcp<2>(source, target, Iso::Identity(), IcpConfig());
  EXPECT_GT(r.inlier_ratio, 0.9);
  return r.degeneracy;
}

TEST(Icp, DegeneracyOfCorridorAndRoom) {
  const std::vector<Segment> corridor = {{{-10, -1}, {10, -1}}, {{-10, 1}, {10, 1}}};
  const double corridor_deg = degeneracyOf(corridor, iso(0.0, 0.05, 0.02), 3.0);
  EXPECT_LT(corridor_deg, 0.05);
  EXPECT_GE(corridor_deg, 0.0);
  const std::vector<Segment> room = {
      {{-2, -2}, {2, -2}}, {{2, -2}, {2, 2}}, {{2, 2}, {-2, 2}}, {{-2, 2}, {-2, -2}}};
  const double room_deg = degeneracyOf(room, iso(0.05, 0.05, 0.02), 100.0);
  EXPECT_GT(room_deg, 0.3);
  EXPECT_LE(room_deg, 1.0 + 1e-9);

  // The Hessian of the corridor has (almost) nothing along the corridor axis.
  const MapTarget target(sample(corridor, 0.04, 0.0));
  std::vector<Vec> source;
  for (const Vec& p : sample(corridor, 0.05, 0.5).points)
    if (std::abs(p.x()) < 3.0) source.push_back(p);
  const IcpResult<2> r = alignIcp<2>(source, target, Iso::Identity(), IcpConfig());
  EXPECT_LT(r.hessian(0, 0), 1e-6 * r.hessian(1, 1));
}

TEST(Icp, ConfigValidateRejectsBadValues) {
  EXPECT_TRUE(IcpConfig().validate().empty());
  const std::vector<std::pair<std::string, void (*)(IcpConfig&)>> bad = {
      {"max_iterations", [](IcpConfig& c) { c.max_iterations = 0; }},
      {"max_iterations", [](IcpConfig& c) { c.max_iterations = 1001; }},
      {"max_correspondence_distance", [](IcpConfig& c) { c.max_correspondence_distance = 0.0; }},
      {"max_correspondence_distance",
       [](IcpConfig& c) {
         c.max_correspondence_distance = std::numeric_limits<double>::quiet_NaN();
       }},
      {"min_correspondence_distance", [](IcpConfig& c) { c.min_correspondence_distance = 0.0; }},
      {"min_correspondence_distance", [](IcpConfig& c) { c.min_correspondence_distance = 0.6; }},
      {"trim_ratio", [](IcpConfig& c) { c.trim_ratio = 0.0; }},
      {"trim_ratio", [](IcpConfig& c) { c.trim_ratio = 1.5; }},
      {"trim_ratio", [](IcpConfig& c) { c.trim_ratio = std::numeric_limits<double>::quiet_NaN(); }},
      {"cauchy_scale", [](IcpConfig& c) { c.cauchy_scale = 0.0; }},
      {"cauchy_scale", [](IcpConfig& c) { c.cauchy_scale = -1.0; }},
      {"convergence", [](IcpConfig& c) { c.convergence_translation = 0.0; }},
      {"convergence", [](IcpConfig& c) { c.convergence_rotation = -1e-3; }},
  };
  for (const auto& [field, mutate] : bad) {
    IcpConfig c;
    mutate(c);
    const std::string e = c.validate();
    EXPECT_FALSE(e.empty()) << field;
    EXPECT_NE(e.find(field), std::string::npos) << field << ": " << e;
  }
}

}  // namespace
}  // namespace sparse_nav::core
