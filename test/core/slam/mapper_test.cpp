// The Mapper's registration and insertion (core/slam/mapper).
#include "sparse_nav/core/slam/mapper.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;

using testing::castRay;
using testing::Segment;

/// An 8 x 6 m room with three interior boxes.
std::vector<Segment> world() {
  std::vector<Segment> s;
  auto box = [&s](Vec lo, Vec hi) { testing::addBox(s, lo, hi); };
  box({0.0, 0.0}, {8.0, 6.0});
  box({2.0, 1.5}, {2.6, 2.1});
  box({5.5, 3.5}, {6.3, 4.0});
  box({3.5, 4.3}, {4.0, 4.9});
  return s;
}

/// A simulated 180-beam, 180 deg scanner mounted 10 cm ahead of the base.
class Scanner {
 public:
  explicit Scanner(std::uint32_t seed) : rng_(seed) {}
  LaserScan scan(const Pose2& base, double stamp) {
    LaserScan s;
    s.stamp = stamp;
    s.angle_min = -M_PI / 2;
    s.angle_increment = M_PI / 180.0;
    s.range_min = 0.02;
    s.range_max = 30.0;
    s.laser_in_base = Pose2(0.1, 0.0, 0.0);
    const Pose2 laser = base * s.laser_in_base;
    std::normal_distribution<double> noise(0.0, 0.01);
    for (int i = 0; i < 180; ++i) {
      const double a = laser.yaw + s.angle_min + i * s.angle_increment;
      const double r = castRay(segs_, laser.translation(), Vec(std::cos(a), std::sin(a)));
      s.ranges.push_back(std::isfinite(r) ? static_cast<float>(r + noise(rng_))
                                          : static_cast<float>(s.range_max));
    }
    return s;
  }

 private:
  std::vector<Segment> segs_ = world();
  std::mt19937 rng_;
};

/// A lap around the boxes: straight legs in 10 cm steps, turns in place in 10 deg steps.
std::vector<Pose2> lap(const std::vector<Vec>& corners, bool close) {
  std::vector<Pose2> path;
  const std::size_t legs = close ? corners.size() : corners.size() - 1;
  double yaw = std::atan2(corners[1].y() - corners[0].y(), corners[1].x() - corners[0].x());
  for (std::size_t k = 0; k < legs; ++k) {
    const Vec a = corners[k], b = corners[(k + 1) % corners.size()];
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    // Turn in place towards the leg.
    const double turn = normalizeAngle(heading - yaw);
    const int turn_steps = static_cast<int>(std::ceil(std::abs(turn) / (10.0 * M_PI / 180)));
    for (int i = 1; i <= turn_steps; ++i)
      path.emplace_back(a.x(), a.y(), normalizeAngle(yaw + turn * i / turn_steps));
    yaw = heading;
    const int steps = static_cast<int>(std::round((b - a).norm() / 0.1));
    for (int i = (k == 0 ? 0 : 1); i <= steps; ++i) {
      const Vec p = a + (b - a) * (static_cast<double>(i) / steps);
      path.emplace_back(p.x(), p.y(), heading);
    }
  }
  return path;
}

const std::vector<Vec> kLoop = {{1.2, 0.8}, {7.0, 0.8}, {7.0, 5.2}, {1.2, 5.2}};

/// Odometry: the true increments with Gaussian noise (2 cm, 1 deg per step) accumulated.
std::vector<Pose2> noisyOdometry(const std::vector<Pose2>& truth, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> dxy(0.0, 0.02), dyaw(0.0, M_PI / 180.0);
  std::vector<Pose2> odom{truth.front()};
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Pose2 inc = Pose2::between(truth[i - 1], truth[i]);
    odom.push_back(odom.back() * Pose2(inc.x + dxy(rng), inc.y + dxy(rng), inc.yaw + dyaw(rng)));
  }
  return odom;
}

struct DriveResult {
  std::vector<ScanUpdate> updates;
  double max_xy = 0.0, max_yaw = 0.0;
  double max_odom_xy = 0.0;
};

DriveResult drive(Mapper& mapper, const std::vector<Pose2>& truth, const std::vector<Pose2>& odom,
                  Scanner& scanner, double t0 = 0.0) {
  DriveResult run;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    run.updates.push_back(mapper.processScan(scanner.scan(truth[i], t0 + 0.1 * i), odom[i]));
    const Pose2& p = run.updates.back().pose;
    run.max_xy = std::max(run.max_xy, std::hypot(p.x - truth[i].x, p.y - truth[i].y));
    run.max_yaw = std::max(run.max_yaw, std::abs(normalizeAngle(p.yaw - truth[i].yaw)));
    run.max_odom_xy =
        std::max(run.max_odom_xy, std::hypot(odom[i].x - truth[i].x, odom[i].y - truth[i].y));
  }
  return run;
}

void expectEpsRule(const SparsePointMap2& map) {
  const double e2 = map.config().eps_d * map.config().eps_d;
  const auto& pts = map.points();
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = i + 1; j < pts.size(); ++j)
      ASSERT_GE((pts[i].position - pts[j].position).squaredNorm(), e2)
          << "map points " << i << " and " << j << " closer than eps_D";
}

TEST(Mapper, TracksASimulatedLapAndKeepsTheEpsRule) {
  const auto truth = lap(kLoop, true);
  ASSERT_GT(truth.size(), 200u);
  const auto odom = noisyOdometry(truth, 3);
  Scanner scanner(4);
  MapperConfig cfg;
  ASSERT_TRUE(cfg.validate().empty()) << cfg.validate();
  Mapper mapper(cfg);
  const DriveResult run = drive(mapper, truth, odom, scanner);
  std::printf("lap: %zu scans, max error %.4f m %.3f deg (odometry %.3f m), %zu map points\n",
              truth.size(), run.max_xy, run.max_yaw * 180.0 / M_PI, run.max_odom_xy,
              mapper.map().size());
  // The odometry alone drifts far; the mapper does not.
  EXPECT_GT(run.max_odom_xy, 0.2);
  EXPECT_LT(run.max_xy, 0.05);
  EXPECT_LT(run.max_yaw, 1.5 * M_PI / 180.0);
  ASSERT_EQ(mapper.trajectory().size(), truth.size());
  double traj_max = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    traj_max = std::max(traj_max, std::hypot(mapper.trajectory()[i].x - truth[i].x,
                                             mapper.trajectory()[i].y - truth[i].y));
  EXPECT_LT(traj_max, 0.05);  // also after any revision of past poses
  EXPECT_EQ(run.updates.front().status, ScanUpdate::Status::kFirst);
  const auto& c = mapper.counters();
  EXPECT_EQ(c.scans, truth.size());
  EXPECT_EQ(c.too_few_points, 0u);
  EXPECT_GE(c.registered, truth.size() * 95 / 100);
  EXPECT_EQ(c.scans, c.registered + c.rejected + c.too_few_points + 1);
  EXPECT_EQ(c.filter.valid + c.filter.nan_or_inf + c.filter.below_min + c.filter.max_range,
            truth.size() * 180);

  // The map: points on the walls, never closer than eps_D.
  const auto& map = mapper.map();
  EXPECT_GT(map.size(), 100u);
  EXPECT_LT(map.size(), 400u);  // ~34 m of walls at 0.2 m, not one point per scan
  expectEpsRule(map);
  const auto segs = world();
  for (const auto& p : map.points()) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& s : segs) {
      const Vec ab = s.b - s.a;
      const double t = std::clamp((p.position - s.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      d = std::min(d, (s.a + t * ab - p.position).norm());
    }
    EXPECT_LT(d, 0.08) << "map point " << p.position.transpose() << " is on no wall";
  }
  // Free space was observed in the middle of the room, not inside a box.
  EXPECT_TRUE(mapper.freeSpace().isObservedFree({4.5, 3.0}));
  EXPECT_FALSE(mapper.freeSpace().isObservedFree({2.3, 1.8}));
  EXPECT_FALSE(mapper.freeSpace().isObservedFree({12.0, 3.0}));
}

TEST(Mapper, TooFewPointsKeepsThePrior) {
  const auto truth = lap(kLoop, false);
  const auto odom = noisyOdometry(truth, 5);
  Scanner scanner(6);
  MapperConfig cfg;
  Mapper mapper(cfg);
  for (int i = 0; i < 20; ++i) mapper.processScan(scanner.scan(truth[i], 0.1 * i), odom[i]);
  const std::size_t map_size = mapper.map().size();
  for (const int valid : {cfg.min_points - 1, 3, 0}) {
    const int i = static_cast<int>(mapper.counters().scans);
    LaserScan s = scanner.scan(truth[i], 0.1 * i);
    int kept = 0;
    for (std::size_t b = 0; b < s.ranges.size(); ++b)
      if (b % 7 != 0 || kept++ >= valid) s.ranges[b] = std::numeric_limits<float>::quiet_NaN();
    const Pose2 before = mapper.pose();
    const std::size_t too_few = mapper.counters().too_few_points;
    const ScanUpdate up = mapper.processScan(s, odom[i]);
    EXPECT_EQ(up.status, ScanUpdate::Status::kTooFewPoints) << valid;
    EXPECT_EQ(up.valid_points, valid);
    EXPECT_EQ(mapper.counters().too_few_points, too_few + 1);
    // The prior is the last pose moved by the odometry increment, and it is kept as it is.
    const Pose2 prior = before * Pose2::between(odom[i - 1], odom[i]);
    EXPECT_NEAR(up.prior.x, prior.x, 1e-9);
    EXPECT_NEAR(up.prior.y, prior.y, 1e-9);
    EXPECT_NEAR(up.prior.yaw, prior.yaw, 1e-9);
    EXPECT_EQ(up.pose.x, up.prior.x);
    EXPECT_EQ(up.pose.y, up.prior.y);
    EXPECT_EQ(up.pose.yaw, up.prior.yaw);
    EXPECT_EQ(mapper.trajectory().back().x, up.prior.x);
    EXPECT_EQ(mapper.pose().x, up.prior.x);
    EXPECT_EQ(mapper.map().size(), map_size);
    EXPECT_EQ(up.inserted, 0);
  }
  // Exactly min_points valid points are enough.
  const int i = static_cast<int>(mapper.counters().scans);
  LaserScan s = scanner.scan(truth[i], 0.1 * i);
  int kept = 0;
  for (std::size_t b = 0; b < s.ranges.size(); ++b)
    if (b % 7 != 0 || kept++ >= cfg.min_points)
      s.ranges[b] = std::numeric_limits<float>::quiet_NaN();
  const ScanUpdate up = mapper.processScan(s, odom[i]);
  EXPECT_EQ(up.valid_points, cfg.min_points);
  EXPECT_NE(up.status, ScanUpdate::Status::kTooFewPoints);
}

TEST(Mapper, DegeneratePriorTakesTheCorridorAxisFromOdometry) {
  // A featureless corridor (walls at y = 0 and y = 2, ends beyond the 8 m range): the match pins
  // y and yaw but not x. Odometry is exact along x and drifts 1 cm per scan sideways. With
  // degenerate_prior = 1 the position along the corridor is the odometry's, and y is still
  // corrected by the match.
  std::vector<Segment> walls = {{{-100.0, 0.0}, {100.0, 0.0}}, {{-100.0, 2.0}, {100.0, 2.0}}};
  const auto scan = [&walls](const Pose2& base, double stamp) {
    LaserScan s = testing::scanner360(stamp, 8.0);
    for (int i = 0; i < 360; ++i) {
      const double a = base.yaw + s.angle_min + i * s.angle_increment;
      const double r = castRay(walls, base.translation(), Vec(std::cos(a), std::sin(a)));
      s.ranges.push_back(r <= s.range_max ? static_cast<float>(r) : s.range_max);
    }
    return s;
  };
  MapperConfig cfg;
  cfg.degenerate_prior = 1.0;
  Mapper mapper(cfg);
  double worst_x = 0.0, worst_y = 0.0, worst_degeneracy = 0.0;
  int registered = 0;
  for (int k = 0; k <= 100; ++k) {
    const Pose2 truth(0.1 * k, 1.0, 0.0);
    const Pose2 odom(0.1 * k, 1.0 + 0.01 * k, 0.0);
    const ScanUpdate up = mapper.processScan(scan(truth, 0.1 * k), odom);
    if (up.status != ScanUpdate::Status::kRegistered) continue;
    ++registered;
    worst_x = std::max(worst_x, std::abs(up.pose.x - truth.x));
    worst_y = std::max(worst_y, std::abs(up.pose.y - truth.y));
    worst_degeneracy = std::max(worst_degeneracy, up.icp.degeneracy);
  }
  EXPECT_GE(registered, 95);
  EXPECT_LT(worst_degeneracy, 0.05) << "the corridor should be degenerate";
  EXPECT_LT(worst_x, 1e-3) << "x must follow the (exact) odometry";
  EXPECT_LT(worst_y, 0.03) << "y must still be corrected by the match (odometry: 1 m off)";

  MapperConfig bad;
  bad.degenerate_prior = 1.5;
  EXPECT_NE(bad.validate().find("degenerate_prior"), std::string::npos);
}

TEST(Mapper, LocalizationOnlyDoesNotChangeTheMap) {
  const auto truth = lap(kLoop, true);
  const auto odom = noisyOdometry(truth, 7);
  Scanner scanner(8);
  Mapper mapper{MapperConfig()};
  drive(mapper, truth, odom, scanner);
  const std::size_t size = mapper.map().size();
  MapSnapshot before;
  mapper.freeSpace().toSnapshot(before);

  mapper.setLocalizationOnly(true);
  EXPECT_TRUE(mapper.config().localization_only);
  // A second lap on another line through the room.
  const auto truth2 = lap({{1.0, 3.0}, {4.6, 3.0}, {4.6, 1.0}, {7.2, 1.0}}, false);
  std::vector<Pose2> odom2 = noisyOdometry(truth2, 9);
  // Odometry continues in its own frame: start the second run from the mapper's pose.
  mapper.setPose(truth2.front());
  const DriveResult run = drive(mapper, truth2, odom2, scanner, 100.0);
  EXPECT_EQ(mapper.map().size(), size);
  for (const auto& u : run.updates) EXPECT_EQ(u.inserted, 0);
  MapSnapshot after;
  mapper.freeSpace().toSnapshot(after);
  EXPECT_EQ(after.free_cells, before.free_cells);
  std::printf("localization: max error %.4f m\n", run.max_xy);
  EXPECT_LT(run.max_xy, 0.05);
  expectEpsRule(mapper.map());
}

// setPose with the odometry reading of that moment: the robot turns and drives before its first
// scan, and that motion must be in the first scan's pose (it seeds the whole map). Without the
// reading the first scan is placed at the set pose itself, off by the whole motion.
TEST(Mapper, SetPoseWithOdometryKeepsTheMotionBeforeTheFirstScan) {
  const Pose2 start(2.0, 1.5, 0.3);
  const Pose2 odom_at_start(10.0, -4.0, 2.0);         // odometry has its own frame
  const Pose2 motion(0.12, 0.03, 0.05);               // driven before the first scan
  const Pose2 odom_at_scan = odom_at_start * motion;  // what odometry reads at the scan
  Scanner scanner(21);
  const LaserScan scan = scanner.scan(start * motion, 1.0);

  Mapper with{MapperConfig()};
  with.setPose(start, odom_at_start);
  const ScanUpdate a = with.processScan(scan, odom_at_scan);
  const Pose2 expected = start * motion;
  EXPECT_NEAR(a.pose.x, expected.x, 1e-9);
  EXPECT_NEAR(a.pose.y, expected.y, 1e-9);
  EXPECT_NEAR(a.pose.yaw, expected.yaw, 1e-9);

  Mapper without{MapperConfig()};
  without.setPose(start);
  const ScanUpdate b = without.processScan(scan, odom_at_scan);
  EXPECT_NEAR(b.pose.x, start.x, 1e-9);  // the documented fallback: placed at the set pose
  EXPECT_NEAR(b.pose.yaw, start.yaw, 1e-9);

  // A non-finite reading is ignored, as a scan's would be.
  Mapper nan_odometry{MapperConfig()};
  nan_odometry.setPose(start, Pose2(std::nan(""), 0.0, 0.0));
  const ScanUpdate c = nan_odometry.processScan(scan, odom_at_scan);
  EXPECT_TRUE(c.pose.isFinite());
  EXPECT_NEAR(c.pose.x, start.x, 1e-9);
}

/// releaseField frees the field (the memory the offline tool gives back before the map file's
/// snapshot) and changes nothing the snapshot holds; a scan afterwards is refused loudly, and
/// after reset() the map takes scans again.
TEST(Mapper, ReleaseFieldKeepsTheSnapshotAndRefusesScans) {
  const auto truth = lap(kLoop, true);
  const auto odom = noisyOdometry(truth, 11);
  Scanner scanner(12);
  Mapper mapper{MapperConfig()};
  drive(mapper, truth, odom, scanner);
  const MapSnapshot before = mapper.snapshot();
  const std::size_t bytes = mapper.memoryBytes();
  ASSERT_GT(mapper.field().memoryBytes(), 0u);
  mapper.releaseField();
  EXPECT_EQ(mapper.field().memoryBytes(), 0u);
  EXPECT_LT(mapper.memoryBytes() + mapper.field().memoryBytes(), bytes);
  const MapSnapshot after = mapper.snapshot();
  ASSERT_EQ(after.points.size(), before.points.size());
  for (std::size_t i = 0; i < before.points.size(); ++i)
    ASSERT_TRUE(after.points[i].x == before.points[i].x &&
                after.points[i].y == before.points[i].y &&
                after.points[i].normal_x == before.points[i].normal_x &&
                after.points[i].keyframe == before.points[i].keyframe)
        << i;
  EXPECT_EQ(after.free_cells, before.free_cells);
  EXPECT_EQ(after.keyframes.size(), before.keyframes.size());
  EXPECT_THROW(mapper.processScan(scanner.scan(truth[3], 99.0), std::nullopt), std::logic_error);
  mapper.reset();
  const ScanUpdate up = mapper.processScan(scanner.scan(truth[3], 100.0), std::nullopt);
  EXPECT_NE(up.status, ScanUpdate::Status::kRejected);
  EXPECT_GT(mapper.field().memoryBytes(), 0u);
}

TEST(Mapper, SnapshotRoundTrip) {
  const auto truth = lap(kLoop, true);
  const auto odom = noisyOdometry(truth, 11);
  Scanner scanner(12);
  Mapper mapper{MapperConfig()};
  drive(mapper, truth, odom, scanner);
  const MapSnapshot s = mapper.snapshot();
  ASSERT_EQ(s.points.size(), mapper.map().size());
  EXPECT_EQ(s.eps_d, mapper.config().map.eps_d);
  EXPECT_FALSE(s.keyframes.empty());
  EXPECT_EQ(s.free_cells.size(), static_cast<std::size_t>(s.free_width) * s.free_height);

  Mapper loaded{MapperConfig()};
  loaded.loadSnapshot(s);
  ASSERT_EQ(loaded.map().size(), mapper.map().size());
  for (std::uint32_t i = 0; i < mapper.map().size(); ++i) {
    const auto& a = mapper.map().point(i);
    const auto& b = loaded.map().point(i);
    ASSERT_EQ(a.position, b.position) << i;
    ASSERT_EQ(a.local, b.local) << i;
    ASSERT_EQ(a.keyframe, b.keyframe) << i;
    ASSERT_NEAR((a.normal - b.normal).norm(), 0.0, 1e-6) << i;  // stored as float
  }
  const MapSnapshot s2 = loaded.snapshot();
  ASSERT_EQ(s2.points.size(), s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto& a = s.points[i];
    const auto& b = s2.points[i];
    ASSERT_TRUE(a.x == b.x && a.y == b.y && a.local_x == b.local_x && a.local_y == b.local_y &&
                a.normal_x == b.normal_x && a.normal_y == b.normal_y && a.keyframe == b.keyframe)
        << "point " << i;
  }
  ASSERT_EQ(s2.keyframes.size(), s.keyframes.size());
  for (std::size_t i = 0; i < s.keyframes.size(); ++i) {
    EXPECT_EQ(s2.keyframes[i].id, s.keyframes[i].id);
    EXPECT_EQ(s2.keyframes[i].pose.x, s.keyframes[i].pose.x);
  }
  EXPECT_EQ(s2.free_cells, s.free_cells);
  EXPECT_EQ(s2.free_width, s.free_width);
  EXPECT_EQ(s2.free_origin_x, s.free_origin_x);
  EXPECT_EQ(s2.eps_d, s.eps_d);
  EXPECT_TRUE(loaded.trajectory().empty());

  // The loaded map localizes a scan.
  loaded.setPose(Pose2(truth[30].x + 0.05, truth[30].y - 0.05, truth[30].yaw + 0.03));
  const ScanUpdate up = loaded.processScan(scanner.scan(truth[31], 50.0), std::nullopt);
  EXPECT_EQ(up.status, ScanUpdate::Status::kRegistered);
  EXPECT_LT(std::hypot(up.pose.x - truth[31].x, up.pose.y - truth[31].y), 0.05);

  // An inconsistent snapshot is refused and leaves the map untouched.
  MapSnapshot bad = s;
  bad.free_cells.pop_back();
  const std::size_t n = loaded.map().size();
  EXPECT_THROW(loaded.loadSnapshot(bad), std::invalid_argument);
  EXPECT_EQ(loaded.map().size(), n);
  bad = s;
  bad.points[3].x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(loaded.loadSnapshot(bad), std::invalid_argument);
  EXPECT_EQ(loaded.map().size(), n);
  bad = s;
  bad.eps_d = 0.0;
  EXPECT_THROW(loaded.loadSnapshot(bad), std::invalid_argument);
  EXPECT_EQ(loaded.map().size(), n);
}

struct BadField {
  const char* name;  ///< must appear in what()
  std::function<void(MapperConfig&)> mutate;
};

void expectRefused(const std::vector<BadField>& fields) {
  for (const auto& f : fields) {
    MapperConfig cfg;
    f.mutate(cfg);
    try {
      Mapper m(cfg);
      ADD_FAILURE() << f.name << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(f.name), std::string::npos)
          << f.name << " not named in \"" << e.what() << "\"";
    } catch (...) {
      ADD_FAILURE() << f.name << ": not std::invalid_argument";
    }
  }
}

TEST(Mapper, InvalidConfigThrowsNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NO_THROW(Mapper{MapperConfig()});
  expectRefused({
      {"eps_d", [](MapperConfig& c) { c.map.eps_d = -0.2; }},
      {"eps_d", [nan](MapperConfig& c) { c.map.eps_d = nan; }},
      {"resolution", [](MapperConfig& c) { c.field.resolution = 0.0; }},
      {"score_sigma", [](MapperConfig& c) { c.field.score_sigma = 0.0; }},
      {"resolution", [](MapperConfig& c) { c.free_space.resolution = -1.0; }},
      {"max_ray_length", [](MapperConfig& c) { c.free_space.max_ray_length = 0.0; }},
      {"min_range", [](MapperConfig& c) { c.scan.min_range = -1.0; }},
      {"max_range", [](MapperConfig& c) { c.scan.max_range = 0.0; }},
      {"max_iterations", [](MapperConfig& c) { c.icp.max_iterations = 0; }},
      {"trim_ratio", [](MapperConfig& c) { c.icp.trim_ratio = 1.5; }},
      {"cauchy_scale", [](MapperConfig& c) { c.icp.cauchy_scale = 0.0; }},
      {"fine_yaw_step", [](MapperConfig& c) { c.search.fine_yaw_step = 0.0; }},
      {"coarse_candidates", [](MapperConfig& c) { c.search.coarse_candidates = 0; }},
      {"radius", [](MapperConfig& c) { c.field.radius = 0.3; }},  // < icp max distance 0.5
      {"min_points", [](MapperConfig& c) { c.min_points = 2; }},
      {"icp_subsample", [](MapperConfig& c) { c.icp_subsample = -0.1; }},
      {"search_subsample", [nan](MapperConfig& c) { c.search_subsample = nan; }},
      {"normal_radius", [](MapperConfig& c) { c.normal_radius = 0.0; }},
      {"min_inlier_ratio", [](MapperConfig& c) { c.min_inlier_ratio = 1.5; }},
      {"max_rms_residual", [](MapperConfig& c) { c.max_rms_residual = 0.0; }},
      {"max_correction_xy", [](MapperConfig& c) { c.max_correction_xy = -1.0; }},
      {"max_correction_yaw", [](MapperConfig& c) { c.max_correction_yaw = 0.0; }},
  });
}

// The window fields share one message in MapperConfig::validate(): it must name the field.
TEST(Mapper, InvalidWindowConfigThrowsNamingTheField) {
  const double inf = std::numeric_limits<double>::infinity();
  expectRefused({
      {"odom_alpha1", [](MapperConfig& c) { c.odom_alpha1 = -0.1; }},
      {"odom_alpha2", [](MapperConfig& c) { c.odom_alpha2 = -0.1; }},
      {"odom_alpha3", [](MapperConfig& c) { c.odom_alpha3 = -0.1; }},
      {"odom_alpha4", [](MapperConfig& c) { c.odom_alpha4 = -0.1; }},
      {"window_sigmas", [inf](MapperConfig& c) { c.window_sigmas = inf; }},
      {"window_xy_base", [](MapperConfig& c) { c.window_xy_base = -1.0; }},
      {"window_yaw_base", [](MapperConfig& c) { c.window_yaw_base = -1.0; }},
      {"window_xy_max", [](MapperConfig& c) { c.window_xy_max = -1.0; }},
      {"window_yaw_max", [](MapperConfig& c) { c.window_yaw_max = -1.0; }},
      {"window_xy_no_odometry", [](MapperConfig& c) { c.window_xy_no_odometry = -1.0; }},
      {"window_yaw_no_odometry", [](MapperConfig& c) { c.window_yaw_no_odometry = -1.0; }},
  });
}

TEST(Mapper, PlainLoopWithoutInitStillRuns) {
  const auto truth = lap(kLoop, true);
  const auto odom = noisyOdometry(truth, 13);
  Scanner scanner(14);
  MapperConfig cfg;
  cfg.init = MapperConfig::Init::kNone;
  Mapper mapper(cfg);
  const DriveResult run = drive(mapper, truth, odom, scanner);
  EXPECT_EQ(mapper.trajectory().size(), truth.size());
  EXPECT_GE(mapper.counters().registered, truth.size() * 9 / 10);
  for (const auto& u : run.updates) EXPECT_EQ(u.search_score, 0.0);  // no search ran
  std::printf("plain loop: max error %.4f m %.3f deg, %zu registered\n", run.max_xy,
              run.max_yaw * 180.0 / M_PI, mapper.counters().registered);
  EXPECT_LT(run.max_xy, 0.15);
  EXPECT_GT(mapper.map().size(), 100u);
  expectEpsRule(mapper.map());
}

TEST(Mapper, ResetEmptiesEverything) {
  const auto truth = lap(kLoop, false);
  const auto odom = noisyOdometry(truth, 15);
  Scanner scanner(16);
  Mapper mapper{MapperConfig()};
  for (int i = 0; i < 40; ++i) mapper.processScan(scanner.scan(truth[i], 0.1 * i), odom[i]);
  ASSERT_GT(mapper.map().size(), 0u);
  mapper.reset();
  EXPECT_TRUE(mapper.map().empty());
  EXPECT_TRUE(mapper.trajectory().empty());
  EXPECT_EQ(mapper.counters().scans, 0u);
  EXPECT_EQ(mapper.counters().registered, 0u);
  EXPECT_EQ(mapper.counters().filter.valid, 0u);
  EXPECT_TRUE(mapper.freeSpace().grid().empty());
  EXPECT_TRUE(mapper.snapshot().points.empty());
  EXPECT_TRUE(mapper.snapshot().keyframes.empty());
  EXPECT_EQ(mapper.pose().x, 0.0);
  EXPECT_EQ(mapper.pose().yaw, 0.0);
  // It starts over like a new mapper: the first scan is "first", at its odometry pose.
  const ScanUpdate up = mapper.processScan(scanner.scan(truth[50], 9.0), odom[50]);
  EXPECT_EQ(up.status, ScanUpdate::Status::kFirst);
  EXPECT_EQ(up.pose.x, odom[50].x);
  EXPECT_EQ(up.pose.yaw, odom[50].yaw);
  EXPECT_EQ(mapper.trajectory().size(), 1u);
  EXPECT_GT(mapper.map().size(), 0u);
  EXPECT_EQ(mapper.snapshot().keyframes.front().id, 0u);
}

}  // namespace
}  // namespace sparse_nav::core
