// Micro-benchmarks of the SLAM core's inner operations on a synthetic 40 x 40 m office-like
// point set, so that a change to one of them shows up in isolation. Run:
//   build/bin/core_micro --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "sparse_nav/core/slam/correlative_matcher.hpp"
#include "sparse_nav/core/slam/icp.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/relocalizer.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace {

using sparse_nav::core::NearestPointField;
using sparse_nav::core::Pose2;
using sparse_nav::core::SparsePointMap2;

/// Walls of a grid of 4 x 4 m rooms, sampled every 2 cm with 1 cm noise.
std::vector<Eigen::Vector2d> officeWalls() {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k <= 10; ++k)
    for (double t = 0.0; t < 40.0; t += 0.02) {
      pts.emplace_back(4.0 * k + noise(rng), t);
      pts.emplace_back(t, 4.0 * k + noise(rng));
    }
  return pts;
}

struct Fixture {
  SparsePointMap2 map;
  NearestPointField field;
  Fixture() {
    for (const auto& p : officeWalls()) {
      const auto i = map.insert(p, p, Eigen::Vector2d::Zero(), 0);
      if (i)
        field.addPoint(p, static_cast<std::int32_t>(*i), [this](std::int32_t j) {
          return map.point(static_cast<std::uint32_t>(j)).position;
        });
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_SparseMapInsertRefused(benchmark::State& state) {
  const Fixture& f = fixture();
  SparsePointMap2 map = f.map;  // copy: inserts near existing points are refused by eps_D
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 40.0);
  for (auto _ : state) {
    const Eigen::Vector2d p(4.0 * static_cast<int>(u(rng) / 4.0) + 0.05, u(rng));
    benchmark::DoNotOptimize(map.insert(p, p, Eigen::Vector2d::Zero(), 1));
  }
}
BENCHMARK(BM_SparseMapInsertRefused);

void BM_SparseMapNearest(benchmark::State& state) {
  const Fixture& f = fixture();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 40.0);
  for (auto _ : state) benchmark::DoNotOptimize(f.map.nearest({u(rng), u(rng)}, 0.5));
}
BENCHMARK(BM_SparseMapNearest);

void BM_FieldNearest(benchmark::State& state) {
  const Fixture& f = fixture();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 40.0);
  for (auto _ : state) benchmark::DoNotOptimize(f.field.nearestIndex({u(rng), u(rng)}));
}
BENCHMARK(BM_FieldNearest);

/// A 180-beam-like scan of the office from (10.5, 10.5): every 5th wall point within 8 m.
std::vector<Eigen::Vector2d> scanAt(const Pose2& pose) {
  std::vector<Eigen::Vector2d> scan;
  const auto walls = officeWalls();
  for (std::size_t i = 0; i < walls.size(); i += 5)
    if ((walls[i] - pose.translation()).norm() < 8.0)
      scan.push_back(pose.inverse().transform(walls[i]));
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < scan.size(); i += std::max<std::size_t>(1, scan.size() / 180))
    out.push_back(scan[i]);
  return out;
}

void BM_CorrelativeSearch(benchmark::State& state) {
  const Fixture& f = fixture();
  const Pose2 truth(10.5, 10.7, 0.3);
  const auto scan = scanAt(truth);
  sparse_nav::core::SearchWindow w;
  w.xy = 0.3;
  w.yaw = 0.15;
  const Pose2 prior(10.6, 10.6, 0.33);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        sparse_nav::core::correlativeSearch(scan, scan, f.field, prior, w, {}));
  state.counters["points"] = static_cast<double>(scan.size());
}
BENCHMARK(BM_CorrelativeSearch);

struct FieldTarget {
  const Fixture& f;
  bool nearest(const Eigen::Vector2d& q, double d, Eigen::Vector2d& p, Eigen::Vector2d& n) const {
    const auto nb = f.map.nearest(q, d);
    if (!nb) return false;
    p = f.map.point(nb->index).position;
    n = Eigen::Vector2d::Zero();
    return true;
  }
};

void BM_IcpPointToPoint(benchmark::State& state) {
  const Fixture& f = fixture();
  const Pose2 truth(10.5, 10.7, 0.3);
  const auto scan = scanAt(truth);
  Eigen::Isometry2d init = Eigen::Isometry2d::Identity();
  init.linear() = Pose2(0, 0, 0.32).rotation();
  init.translation() = Eigen::Vector2d(10.55, 10.65);
  sparse_nav::core::IcpConfig config;
  config.metric = sparse_nav::core::IcpConfig::Metric::kPointToPoint;
  for (auto _ : state)
    benchmark::DoNotOptimize(sparse_nav::core::alignIcp<2>(scan, FieldTarget{f}, init, config));
}
BENCHMARK(BM_IcpPointToPoint);

/// Relocalization (relocalizer.hpp) over a 50 x 50 m map: a hall with 40 random boxes and
/// partition walls (not self-similar), mapped with the eps_D rule; a 360-beam, 30 m scan from a
/// pose the search is not told anything about (whole map, every heading).
struct RelocFixture {
  struct Seg {
    Eigen::Vector2d a, b;
  };
  std::vector<Seg> segs;
  SparsePointMap2 map;
  NearestPointField field;
  sparse_nav::core::ScorePyramid pyramid;
  RelocFixture() {
    auto box = [this](double x0, double y0, double x1, double y1) {
      segs.push_back({{x0, y0}, {x1, y0}});
      segs.push_back({{x1, y0}, {x1, y1}});
      segs.push_back({{x1, y1}, {x0, y1}});
      segs.push_back({{x0, y1}, {x0, y0}});
    };
    box(0, 0, 50, 50);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(2.0, 46.0), size(0.4, 2.5);
    for (int k = 0; k < 40; ++k) {
      const double x = u(rng), y = u(rng);
      box(x, y, x + size(rng), y + size(rng));
    }
    for (int k = 0; k < 10; ++k) {  // partition walls
      const double x = u(rng), y = u(rng), l = 2.0 + size(rng) * 2.0;
      if (k % 2)
        segs.push_back({{x, y}, {x + l, y}});
      else
        segs.push_back({{x, y}, {x, y + l}});
    }
    for (const Seg& s : segs) {
      const double len = (s.b - s.a).norm();
      for (double t = 0.0; t <= len; t += 0.02) {
        const Eigen::Vector2d p = s.a + (s.b - s.a) * (t / len);
        const auto i = map.insert(p, p, Eigen::Vector2d::Zero(), 0);
        if (i)
          field.addPoint(p, static_cast<std::int32_t>(*i), [this](std::int32_t j) {
            return map.point(static_cast<std::uint32_t>(j)).position;
          });
      }
    }
    pyramid = sparse_nav::core::ScorePyramid(field.coarseScores(), 6);
  }
  double cast(const Eigen::Vector2d& o, const Eigen::Vector2d& d) const {
    double best = 30.0;
    for (const Seg& s : segs) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double v = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 1e-9 && v >= 0.0 && v <= 1.0) best = std::min(best, t);
    }
    return best;
  }
  /// Base-frame points of a 360-beam scan at `pose`, thinned to one per 0.2 m voxel-ish step.
  std::vector<Eigen::Vector2d> scan(const Pose2& pose) const {
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < 360; ++i) {
      const double a = pose.yaw + i * M_PI / 180.0;
      const double r = cast(pose.translation(), {std::cos(a), std::sin(a)});
      if (r < 29.9)
        pts.push_back(pose.inverse().transform(pose.translation() +
                                               r * Eigen::Vector2d(std::cos(a), std::sin(a))));
    }
    return pts;
  }
};

const RelocFixture& relocFixture() {
  static const RelocFixture f;
  return f;
}

void BM_RelocalizeWholeMap50m(benchmark::State& state) {
  const RelocFixture& f = relocFixture();
  const Pose2 truth(31.3, 17.6, 2.1);
  const auto pts = f.scan(truth);
  const auto window = sparse_nav::core::wholeMapWindow(f.pyramid);
  sparse_nav::core::RelocalizationResult r;
  for (auto _ : state) {
    r = sparse_nav::core::relocalize(pts, f.pyramid, window, {});
    benchmark::DoNotOptimize(r);
  }
  state.counters["found"] = r.found;
  state.counters["err_m"] = std::hypot(r.pose.x - truth.x, r.pose.y - truth.y);
  state.counters["err_deg"] =
      std::abs(sparse_nav::core::normalizeAngle(r.pose.yaw - truth.yaw)) * 180.0 / M_PI;
  state.counters["yaws"] = r.yaws;
  state.counters["nodes"] = static_cast<double>(r.nodes);
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_RelocalizeWholeMap50m)->Unit(benchmark::kMillisecond);

/// The worst case: a scan that matches nowhere (the same scan mirrored), which branch and bound
/// cannot cut early; RelocalizerConfig::max_nodes bounds it.
void BM_RelocalizeNoMatch50m(benchmark::State& state) {
  const RelocFixture& f = relocFixture();
  auto pts = f.scan(Pose2(31.3, 17.6, 2.1));
  for (auto& p : pts) p.y() = -p.y();
  const auto window = sparse_nav::core::wholeMapWindow(f.pyramid);
  sparse_nav::core::RelocalizationResult r;
  for (auto _ : state) {
    r = sparse_nav::core::relocalize(pts, f.pyramid, window, {});
    benchmark::DoNotOptimize(r);
  }
  state.counters["found"] = r.found;
  state.counters["truncated"] = r.truncated;
  state.counters["nodes"] = static_cast<double>(r.nodes);
}
BENCHMARK(BM_RelocalizeNoMatch50m)->Unit(benchmark::kMillisecond);

void BM_ScorePyramid50m(benchmark::State& state) {
  const RelocFixture& f = relocFixture();
  for (auto _ : state)
    benchmark::DoNotOptimize(sparse_nav::core::ScorePyramid(f.field.coarseScores(), 6));
  state.counters["MiB"] = static_cast<double>(f.pyramid.memoryBytes()) / (1024.0 * 1024.0);
}
BENCHMARK(BM_ScorePyramid50m)->Unit(benchmark::kMillisecond);

}  // namespace
