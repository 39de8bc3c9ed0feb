// The 3D core: the surface map's exact eps_D rule and queries, point-to-plane ICP recovering
// known 6-DoF offsets, the Mapper3d loop with a constant-velocity prior, config validation, and
// (when ../shared/datasets/balm-realworld is present) real scan pairs against the dataset's poses.
// Covers core/slam3d/mapper3d, surface_map3, rotation_search3 and voxel_filter.

#include "sparse_nav/core/slam3d/mapper3d.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/icp.hpp"
#include "sparse_nav/core/slam3d/surface_map3.hpp"
#include "sparse_nav/core/slam3d/voxel_filter.hpp"
#include "synthetic_scene3.hpp"

namespace sparse_nav::core {
namespace {

using test3::makePose;
using test3::rotationErrorDeg;

std::vector<Eigen::Vector3d> randomCloud(unsigned seed, int n, double extent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) out.emplace_back(u(rng), u(rng), u(rng));
  return out;
}

TEST(SurfaceMap3, EpsRuleIsExactBothWays) {
  for (const double eps : {0.2, 0.5}) {
    SurfaceMap3Config config;
    config.eps_d = eps;
    SurfaceMap3 map(config, 1.0);
    const auto pts = randomCloud(7, 6000, 2.0);
    map.insert(pts, pts, 0);
    const auto& m = map.map().points();
    ASSERT_GT(m.size(), 100u);
    // No two map points closer than eps (brute force).
    for (std::size_t i = 0; i < m.size(); ++i)
      for (std::size_t j = i + 1; j < m.size(); ++j)
        ASSERT_GE((m[i].position - m[j].position).norm(), eps) << i << " " << j;
    // Every refused candidate has a map point closer than eps: nothing was dropped wrongly.
    std::size_t refused = 0;
    for (const auto& p : pts) {
      double best = 1e9;
      for (const auto& q : m) best = std::min(best, (q.position - p).norm());
      if (best > 0.0) {
        ++refused;
        ASSERT_LT(best, eps);
      }
    }
    EXPECT_EQ(refused + m.size(), pts.size());
  }
}

TEST(SurfaceMap3, NearestMatchesBruteForceAndFloorNormalsPointUp) {
  SurfaceMap3 map(SurfaceMap3Config(), 1.0);
  const auto scene = test3::sceneSurface(0.1);
  map.insert(scene, scene, 0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-6.5, 6.5), uy(-4.5, 4.5), uz(-0.5, 3.5);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d q(ux(rng), uy(rng), uz(rng));
    double best = 1e9;
    for (const auto& p : map.map().points()) best = std::min(best, (p.position - q).norm());
    Eigen::Vector3d point, normal;
    const bool found = map.nearest(q, 0.8, point, normal);
    ASSERT_EQ(found, best <= 0.8) << k;
    if (found) {
      ASSERT_NEAR((point - q).norm(), best, 1e-12);
    }
  }
  // A floor point away from walls: its normal is +-z.
  Eigen::Vector3d point, normal;
  ASSERT_TRUE(map.nearest(Eigen::Vector3d(0.0, -1.0, 0.0), 0.3, point, normal));
  EXPECT_GT(std::abs(normal.z()), 0.99);
}

TEST(Icp3, PointToPlaneRecoversKnownSixDofOffsets) {
  const auto scene = test3::sceneSurface(0.05);
  SurfaceMap3 map(SurfaceMap3Config(), 1.0);
  const Eigen::Isometry3d origin = makePose(0.5, 0.0, 1.2, 0, 0, 0);
  {
    const auto scan = voxelSubsample(test3::scanFrom(scene, origin, 0.01, 1), 0.2, 0.0, 100.0);
    std::vector<Eigen::Vector3d> world;
    for (const auto& p : scan) world.push_back(origin * p);
    map.insert(world, scan, 0);
  }
  const Mapper3dConfig defaults;
  const IcpConfig icp = defaults.effectiveIcp();
  const Eigen::Isometry3d offsets[] = {
      makePose(0.25, -0.15, 0.08, 0.03, -0.04, 0.10),
      makePose(-0.3, 0.2, -0.1, -0.05, 0.02, -0.12),
      makePose(0.1, 0.3, 0.05, 0.0, 0.06, 0.2),
  };
  unsigned seed = 10;
  for (const Eigen::Isometry3d& offset : offsets) {
    // The sensor really is at origin * offset; ICP starts from origin.
    const Eigen::Isometry3d truth = origin * offset;
    const auto scan = voxelSubsample(test3::scanFrom(scene, truth, 0.02, seed++), 0.3, 0.0, 100.0);
    const IcpResult<3> r = alignIcp<3>(scan, map, origin, icp);
    EXPECT_LT((r.transform.translation() - truth.translation()).norm(), 0.02);
    EXPECT_LT(rotationErrorDeg(r.transform, truth), 0.3);
    EXPECT_GT(r.inlier_ratio, 0.8);
  }
}

TEST(Mapper3d, ConstantVelocityTracksASyntheticDrive) {
  const auto scene = test3::sceneSurface(0.05);
  Mapper3dConfig config;
  config.min_range = 0.0;
  Mapper3d mapper(config);
  std::vector<Eigen::Isometry3d> truth;
  for (int i = 0; i < 12; ++i) {
    // Speeds up and turns: constant velocity is only a prior, never exactly right.
    const double s = 0.02 * i * i;
    truth.push_back(makePose(-3.0 + s, -0.5 + 0.05 * i, 1.2 + 0.01 * i, 0.0, 0.01 * i, 0.04 * i));
  }
  const Eigen::Isometry3d start_inv = truth[0].inverse();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Scan3Result r = mapper.addScan(test3::scanFrom(scene, truth[i], 0.01, 100 + i));
    if (i > 0) {
      EXPECT_TRUE(r.registered) << i;
    }
    const Eigen::Isometry3d expected = start_inv * truth[i];  // the map frame is scan 0's
    EXPECT_LT((r.pose.translation() - expected.translation()).norm(), 0.03) << i;
    EXPECT_LT(rotationErrorDeg(r.pose, expected), 0.3) << i;
  }
  // The map grows with the observed area, not with the scans: the room at 0.2 m is bounded.
  const std::size_t after_first_pass = mapper.map().size();
  for (int i = 11; i >= 8; --i) mapper.addScan(test3::scanFrom(scene, truth[i], 0.01, 200 + i));
  EXPECT_LE(mapper.map().size(), after_first_pass * 1.02);
}

TEST(Mapper3d, ConfigValidationThrowsNamingTheField) {
  const auto expectThrow = [](Mapper3dConfig c, const std::string& field) {
    try {
      Mapper3d mapper(c);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  Mapper3dConfig c;
  c.map.eps_d = 0.0;
  expectThrow(c, "eps_d");
  c = Mapper3dConfig();
  c.map.eps_d = std::nan("");
  expectThrow(c, "eps_d");
  c = Mapper3dConfig();
  c.voxel = -1.0;
  expectThrow(c, "voxel");
  c = Mapper3dConfig();
  c.max_range = 0.5;
  expectThrow(c, "max_range");
  c = Mapper3dConfig();
  c.icp.huber_scale = 0.0;
  expectThrow(c, "huber_scale");
  c = Mapper3dConfig();
  c.map.normal_radius = 0.1;  // below eps_d
  expectThrow(c, "normal_radius");
  c = Mapper3dConfig();
  c.min_inlier_ratio = 2.0;
  expectThrow(c, "min_inlier_ratio");
  EXPECT_NO_THROW(Mapper3d{Mapper3dConfig()});
}

TEST(VoxelFilter, OnePointPerVoxelAndRangeLimits) {
  const std::vector<Eigen::Vector3d> pts = {{0.01, 0.01, 0.01},       {0.02, 0.03, 0.04},
                                            {0.3, 0.0, 0.0},          {50.0, 0.0, 0.0},
                                            {std::nan(""), 0.0, 0.0}, {-0.01, 0.0, 0.0}};
  const auto out = voxelSubsample(pts, 0.1, 0.0, 10.0);
  ASSERT_EQ(out.size(), 3u);  // the first two share a voxel; 50 m is out; NaN dropped
  EXPECT_EQ(out[0], pts[0]);
  EXPECT_EQ(out[1], pts[2]);
  EXPECT_EQ(out[2], pts[5]);  // -0.01 is in voxel -1, not 0
  EXPECT_EQ(voxelSubsample(pts, 0.0, 0.1, 10.0).size(), 1u);
  EXPECT_EQ(strideSubsample(pts, 2).size(), 2u);
  EXPECT_EQ(strideSubsample(pts, 0).size(), pts.size());
}

TEST(RotationSearch3, FindsATwentyFiveDegreeTurnAndTracksAJerkyDrive) {
  const auto scene = test3::sceneSurface(0.05);
  Mapper3dConfig config;
  config.min_range = 0.0;
  const Eigen::Isometry3d start = makePose(-2.0, 0.0, 1.2, 0, 0, 0);
  // A turn rate that reverses: +20 deg, then -25 deg about an oblique axis, then +15 deg.
  const std::vector<Eigen::Isometry3d> truth = {start,
                                                start * makePose(0.1, 0.0, 0.0, 0.0, 0.0, 0.35),
                                                start * makePose(0.3, 0.1, 0.05, 0.15, -0.1, -0.1),
                                                start * makePose(0.5, 0.1, 0.0, 0.0, 0.1, 0.2)};
  for (const bool search : {true, false}) {
    config.rotation_search = search;
    Mapper3d mapper(config);
    double worst_deg = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const Scan3Result r = mapper.addScan(test3::scanFrom(scene, truth[i], 0.01, 300 + i));
      const Eigen::Isometry3d expected = truth[0].inverse() * truth[i];
      worst_deg = std::max(worst_deg, rotationErrorDeg(r.pose, expected));
      if (search) {
        EXPECT_LT((r.pose.translation() - expected.translation()).norm(), 0.03) << i;
      }
    }
    // Without the search the constant-velocity prior is 25-45 deg off: ICP must fail, or the
    // test does not exercise the search.
    if (search) {
      EXPECT_LT(worst_deg, 0.3);
    } else {
      EXPECT_GT(worst_deg, 2.0);
    }
  }
}

// --- real scans, when the shared dataset is present ---

std::vector<Eigen::Vector3d> readBinaryXyz(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line, data;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    if (line.rfind("POINTS ", 0) == 0) n = std::stoul(line.substr(7));
    if (line.rfind("DATA", 0) == 0) break;
  }
  std::vector<float> xyz(3 * n);
  in.read(reinterpret_cast<char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * 4));
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; in && i < n; ++i)
    out.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  return out;
}

TEST(Mapper3d, RealBalmPairsAgreeWithTheDatasetPoses) {
  const std::string dir = std::string(SPARSE_NAV_SOURCE_DIR) + "/../shared/datasets/balm-realworld";
  std::ifstream poses_file(dir + "/poses.tum");
  if (!poses_file) GTEST_SKIP() << dir << " not present";
  std::vector<Eigen::Isometry3d> ref;
  std::string line;
  while (std::getline(poses_file, line)) {
    if (line.empty() || line[0] == '#') continue;
    double t, x, y, z, qx, qy, qz, qw;
    if (std::sscanf(line.c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf", &t, &x, &y, &z, &qx, &qy, &qz,
                    &qw) != 8)
      continue;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    p.translation() = Eigen::Vector3d(x, y, z);
    ref.push_back(p);
  }
  // Pairs where the sensor moves (it stands still for the first ~10 scans), among them the
  // fastest turns of the sequence (k = 29: 23.5 deg, 94: 31.6 deg, 52: 19.2 deg in 0.5 s),
  // from an identity prior: only the rotation search brings those within ICP's reach.
  for (const int k : {20, 29, 40, 52, 60, 80, 94}) {
    char a[32], b[32];
    std::snprintf(a, sizeof a, "/scan_%03d.pcd", k);
    std::snprintf(b, sizeof b, "/scan_%03d.pcd", k + 1);
    Mapper3d mapper;
    mapper.addScan(readBinaryXyz(dir + a));
    const Scan3Result r = mapper.addScan(readBinaryXyz(dir + b));  // prior: identity
    const Eigen::Isometry3d expected = ref[k].inverse() * ref[k + 1];
    EXPECT_TRUE(r.registered) << k;
    EXPECT_LT((r.pose.translation() - expected.translation()).norm(), 0.05) << k;
    EXPECT_LT(rotationErrorDeg(r.pose, expected), 0.5) << k;
  }
}

}  // namespace
}  // namespace sparse_nav::core
