// Debug probe (session 16, not a benchmark): localization tracking of scans k..k+n on a log's
// final map from the run's pose of scan k-1, step by step, with pictures.
//   build/bin/kidnap_probe --log aces --scan 162 --follow 3 [--out /tmp/probe]
//   build/bin/kidnap_probe --log intel --sweep 1 --follow 3     (every k: bad at k+3)
//   build/bin/kidnap_probe --log intel --profile 300            (heading profile, see RESULTS)
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "log_records.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/icp_targets.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/image.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/io/map_file.hpp"

using namespace sparse_nav;

namespace {
using Log = bench::LogRecords;
using bench::readLogRecords;
std::string fmt(const core::Pose2& p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.3f, %.3f, %.2f deg)", p.x, p.y, p.yaw * 180 / M_PI);
  return b;
}
std::string diff(const core::Pose2& a, const core::Pose2& b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3f m / %+.2f deg", std::hypot(a.x - b.x, a.y - b.y),
                core::normalizeAngle(a.yaw - b.yaw) * 180 / M_PI);
  return buf;
}
}  // namespace

int main(int argc, char** argv) {
  std::string data = "../shared/datasets", name = "aces", out = "/tmp/probe";
  int k = 162, follow = 3;
  double half = 10.0, res = 0.02;
  bool back = false, sweep = false, landscape = false;
  double seg = 0.0;
  int split = 0, profile = -1;
  bench::forEachOption(argc, argv, "probe", [&](const std::string& n, const std::string& v) {
    if (n == "--log")
      name = v;
    else if (n == "--scan")
      k = std::stoi(v);
    else if (n == "--follow")
      follow = std::stoi(v);
    else if (n == "--out")
      out = v;
    else if (n == "--half")
      half = std::stod(v);
    else if (n == "--res")
      res = std::stod(v);
    else if (n == "--back")
      back = v == "1";
    else if (n == "--sweep")
      sweep = v == "1";
    else if (n == "--split")
      split = std::stoi(v);
    else if (n == "--profile")
      profile = std::stoi(v);
    else if (n == "--landscape")
      landscape = v == "1";
    else if (n == "--seg")
      seg = std::stod(v);
    else
      return false;
    return true;
  });
  const Log log = readLogRecords(data + "/" + name + "-odom.log.gz");
  const Log ref = readLogRecords(data + "/" + name + "-corrected.log.gz");
  const std::string cache = "/tmp/probe_cache_" + name;
  core::MapSnapshot snapshot;
  std::vector<core::Pose2> poses;
  {
    std::ifstream in(cache + ".poses");
    if (in) {
      snapshot = io::loadMap(cache + ".map");
      double x, y, t;
      while (in >> x >> y >> t) poses.emplace_back(x, y, t);
    } else {
      const core::MapperConfig config;
      auto front = std::make_unique<core::Mapper>(config);
      core::BatchPass record;
      for (std::size_t i = 0; i < log.scans.size(); ++i)
        record.record(log.scans[i], front->processScan(log.scans[i], log.odometry[i]),
                      log.odometry[i], *front);
      const core::OdometryNoiseAlphas noise =
          front->odometryNoise().odometryOnly(config.info_floor_xy, config.info_floor_yaw);
      const core::BatchPassResult run = record.run(config, &noise);
      {
        std::ofstream f(cache + ".front");
        f.precision(17);
        for (const auto& p : front->trajectory()) f << p.x << " " << p.y << " " << p.yaw << "\n";
      }
      {
        std::ofstream f(cache + ".loops");
        f.precision(17);
        for (const auto& l : run.result.loops)
          f << l.from << " " << l.to << " " << l.measurement.x << " " << l.measurement.y << " "
            << l.measurement.yaw << "\n";
      }
      poses = run.map->trajectory();
      snapshot = run.map->snapshot();
      io::saveMap(cache + ".map", snapshot);
      std::ofstream o(cache + ".poses");
      o.precision(17);
      for (const auto& p : poses) o << p.x << " " << p.y << " " << p.yaw << "\n";
    }
  }
  if (profile >= 0) {
    // Each scan's heading relative to scan `profile`'s against the reference's (deg), for the
    // batch pass's poses and the front end's: a segment whose heading the run got wrong stands
    // out, whichever scan a local alignment would start from.
    std::vector<core::Pose2> front;
    {
      std::ifstream in(cache + ".front");
      double x, y, t;
      while (in >> x >> y >> t) front.emplace_back(x, y, t);
    }
    const auto rel = [&](const std::vector<core::Pose2>& p, std::size_t i) {
      const double d = core::normalizeAngle(p[profile].yaw - p[i].yaw) -
                       core::normalizeAngle(ref.logged[profile].yaw - ref.logged[i].yaw);
      return core::normalizeAngle(d) * 180 / M_PI;
    };
    {
      // The final graph's loops, each against the reference's relative pose of its two scans.
      std::ifstream in(cache + ".loops");
      int a, b;
      double x, y, t;
      while (in >> a >> b >> x >> y >> t) {
        const core::Pose2 m(x, y, t);
        const core::Pose2 r = core::Pose2::between(ref.logged[a], ref.logged[b]);
        const core::Pose2 e = core::Pose2::between(poses[a], poses[b]);
        std::printf("loop %d-%d: measurement vs reference %s, final poses vs measurement %s\n", a,
                    b, diff(m, r).c_str(), diff(e, m).c_str());
      }
    }
    for (std::size_t i = 0; i < poses.size(); ++i)
      std::printf("%zu batch %+.1f front %+.1f\n", i, rel(poses, i),
                  front.size() == poses.size() ? rel(front, i) : NAN);
    return 0;
  }
  core::MapperConfig config;
  config.localization_only = true;
  config.reject_back_faces = back;
  config.field.segment_half_length = seg;
  if (sweep) {
    core::Mapper m(config);
    m.loadSnapshot(snapshot);
    int bad = 0, warn = 0, n = 0;
    std::vector<double> yaws, xys;
    for (std::size_t kk = 50; kk + follow < log.scans.size(); ++kk) {
      m.setPose(poses[kk - 1], log.odometry[kk - 1]);
      core::ScanUpdate up;
      double worst_xy = 0, worst_yaw = 0;
      for (std::size_t j = kk; j <= kk + follow; ++j) {
        up = m.processScan(log.scans[j], log.odometry[j]);
        worst_xy = std::max(worst_xy, std::hypot(up.pose.x - poses[j].x, up.pose.y - poses[j].y));
        worst_yaw = std::max(
            worst_yaw, std::abs(core::normalizeAngle(up.pose.yaw - poses[j].yaw)) * 180 / M_PI);
      }
      const core::Pose2& t = poses[kk + follow];
      const double xy = std::hypot(up.pose.x - t.x, up.pose.y - t.y);
      const double yaw = std::abs(core::normalizeAngle(up.pose.yaw - t.yaw)) * 180 / M_PI;
      ++n;
      xys.push_back(xy);
      yaws.push_back(yaw);
      if (xy > 0.2 || yaw > 3.0 || m.trackingState() != core::TrackingState::kTracking) {
        ++bad;
        std::printf(
            "  bad k=%zu: %.3f m / %.2f deg at k+%d (worst on the way %.3f m / %.2f deg) %s\n", kk,
            xy, yaw, follow, worst_xy, worst_yaw, core::toString(m.trackingState()));
      } else if (xy > 0.1 || yaw > 1.5) {
        ++warn;
      }
    }
    std::printf(
        "%s sweep: %d starts, bad (>0.2 m or >3 deg at k+%d) %d, warn (>0.1 m or >1.5 deg) %d,"
        " p99 %.3f m / %.2f deg, max %.3f m / %.2f deg\n",
        name.c_str(), n, follow, bad, warn, bench::quantile(xys, 0.99), bench::quantile(yaws, 0.99),
        bench::quantile(xys, 1.0), bench::quantile(yaws, 1.0));
    return 0;
  }
  core::Mapper m(config);
  m.loadSnapshot(snapshot);
  m.setPose(poses[k - 1], log.odometry[k - 1]);
  const core::Pose2 align = poses[k - 1] * ref.logged[k - 1].inverse();
  for (int j = k; j <= k + follow; ++j) {
    const core::Pose2 before = m.pose();
    const core::ScanUpdate up = m.processScan(log.scans[j], log.odometry[j]);
    const core::Pose2 truth = align * ref.logged[j];
    std::printf(
        "scan %d: %s %s\n  prior %s (vs run %s)\n  pose %s vs run %s, vs ref %s; run vs ref %s\n"
        "  window %.3f m %.2f deg, search score %.3f, icp it %d inl %.2f rms %.4f degen %.3f\n",
        j, core::toString(up.status), core::toString(up.tracking), fmt(up.prior).c_str(),
        diff(up.prior, poses[j]).c_str(), fmt(up.pose).c_str(), diff(up.pose, poses[j]).c_str(),
        diff(up.pose, truth).c_str(), diff(poses[j], truth).c_str(), up.window.xy,
        up.window.yaw * 180 / M_PI, up.search_score, up.icp.iterations, up.icp.inlier_ratio,
        up.icp.rms_residual, up.icp.degeneracy);
    (void)before;
    // The same scan's ICP from the run's pose and from the reference pose.
    const core::ScanPoints sp = core::scanToPoints(log.scans[j], config.scan);
    const auto icp_pts =
        core::pick(sp.points, core::voxelSubsample(sp.points, config.icp_subsample));
    {
      const auto coarse_pts =
          core::pick(sp.points, core::voxelSubsample(sp.points, 2.0 * config.search_subsample));
      const auto fine_pts =
          core::pick(sp.points, core::voxelSubsample(sp.points, config.search_subsample));
      const core::CorrelativeResult cr = core::correlativeSearch(
          coarse_pts, fine_pts, m.field(), up.prior, up.window, config.search);
      core::SearchWindow tiny;
      tiny.xy = 0.05;
      tiny.yaw = 0.01;
      const core::CorrelativeResult at_run =
          core::correlativeSearch(coarse_pts, fine_pts, m.field(), poses[j], tiny, config.search);
      std::printf("  search -> %s vs run (score %.4f, %ld cands); near run: %s (score %.4f)\n",
                  diff(cr.pose, poses[j]).c_str(), cr.score, cr.candidates,
                  diff(at_run.pose, poses[j]).c_str(), at_run.score);
      const auto r = core::alignIcp<2>(icp_pts, core::FieldIcpTarget{m.field(), m.map(), nullptr},
                                       cr.pose.toIsometry(), config.icp);
      std::printf("  icp from search: -> %s vs run; inl %.2f rms %.4f it %d conv %d\n",
                  diff(core::Pose2::fromIsometry(r.transform), poses[j]).c_str(), r.inlier_ratio,
                  r.rms_residual, r.iterations, r.converged);
    }
    {
      for (int which = 0; which < 2; ++which) {
        const core::Pose2 at = which == 0 ? poses[j] : up.pose;
        int facing = 0, back = 0, none = 0, nonormal = 0;
        for (const auto& q : icp_pts) {
          const Eigen::Vector2d w = at.transform(q);
          const std::int32_t i = m.field().nearestIndex(w);
          if (i < 0) {
            ++none;
            continue;
          }
          const auto& mp = m.map().point(static_cast<std::uint32_t>(i));
          if ((mp.position - w).norm() > 0.15) {
            ++none;
            continue;
          }
          if (mp.normal.squaredNorm() < 0.5) {
            ++nonormal;
            continue;
          }
          const Eigen::Vector2d to(at.x - mp.position.x(), at.y - mp.position.y());
          if (mp.normal.dot(to) >= 0)
            ++facing;
          else
            ++back;
        }
        {
          std::map<int, int> hist;
          for (const auto& q : icp_pts) {
            const Eigen::Vector2d w = at.transform(q);
            const std::int32_t i = m.field().nearestIndex(w);
            if (i < 0) continue;
            const auto& mp = m.map().point(static_cast<std::uint32_t>(i));
            if ((mp.position - w).norm() > 0.1) continue;
            hist[static_cast<int>(mp.keyframe) / 50 * 50]++;
          }
          std::string h;
          for (auto& [kf, c] : hist) h += " " + std::to_string(kf) + ":" + std::to_string(c);
          std::printf("  keyframes (within 0.1 m) at %s:%s\n", which == 0 ? "run" : "tracked",
                      h.c_str());
        }
        std::printf("  faces at %s: facing %d, back %d, no normal %d, none %d (of %zu)\n",
                    which == 0 ? "run" : "tracked", facing, back, nonormal, none, icp_pts.size());
      }
    }
    if (split > 0) {
      // The scan against the map's older points alone (keyframe < split) and its newer ones.
      for (int part = 0; part < 2; ++part) {
        core::MapSnapshot sub = snapshot;
        sub.points.clear();
        for (const auto& p : snapshot.points)
          if ((static_cast<int>(p.keyframe) < split) == (part == 0)) sub.points.push_back(p);
        core::Mapper only(config);
        only.loadSnapshot(sub);
        for (int from = 0; from < 2; ++from) {
          const core::Pose2 s0 = from == 0 ? poses[j] : up.pose;
          const auto r =
              core::alignIcp<2>(icp_pts, core::FieldIcpTarget{only.field(), only.map(), nullptr},
                                s0.toIsometry(), config.icp);
          std::printf(
              "  only keyframes %s %d (%zu points), icp from %s -> %s vs run; rms %.4f inl %.2f "
              "conv %d\n",
              part == 0 ? "<" : ">=", split, sub.points.size(), from == 0 ? "run" : "tracked",
              diff(core::Pose2::fromIsometry(r.transform), poses[j]).c_str(), r.rms_residual,
              r.inlier_ratio, r.converged);
        }
      }
    }
    if (split > 0) {
      // The scans whose points the early part matched: their pose relative to scan j, run vs ref.
      std::map<std::uint32_t, int> kfs;
      for (const auto& q : icp_pts) {
        const Eigen::Vector2d w = up.pose.transform(q);
        const std::int32_t i = m.field().nearestIndex(w);
        if (i < 0) continue;
        const auto& mp = m.map().point(static_cast<std::uint32_t>(i));
        if ((mp.position - w).norm() > 0.1 || static_cast<int>(mp.keyframe) >= split) continue;
        kfs[mp.keyframe]++;
      }
      for (auto& [kf, c] : kfs) {
        if (kf >= poses.size()) continue;
        const core::Pose2 dr = core::Pose2::between(poses[kf], poses[j]);
        const core::Pose2 df = core::Pose2::between(ref.logged[kf], ref.logged[j]);
        std::printf(
            "    early scan %u (%d matches): its pose relative to scan %d, run vs ref: %s\n", kf, c,
            j, diff(dr, df).c_str());
      }
    }
    if (landscape) {
      const auto fine_pts =
          core::pick(sp.points, core::voxelSubsample(sp.points, config.search_subsample));
      const auto coarse_pts =
          core::pick(sp.points, core::voxelSubsample(sp.points, 2.0 * config.search_subsample));
      for (double dy = -6; dy <= 6.01; dy += 1.0) {
        core::Pose2 c0 = poses[j];
        c0.yaw += dy * M_PI / 180;
        core::SearchWindow w;
        w.xy = 0.2;
        w.yaw = 0.004;
        const core::CorrelativeResult cr =
            core::correlativeSearch(coarse_pts, fine_pts, m.field(), c0, w, config.search);
        const auto r = core::alignIcp<2>(icp_pts, core::FieldIcpTarget{m.field(), m.map(), nullptr},
                                         cr.pose.toIsometry(), config.icp);
        std::printf("    yaw %+4.0f: search %s score %.4f; icp -> %s rms %.4f inl %.2f conv %d\n",
                    dy, diff(cr.pose, poses[j]).c_str(), cr.score,
                    diff(core::Pose2::fromIsometry(r.transform), poses[j]).c_str(), r.rms_residual,
                    r.inlier_ratio, r.converged);
      }
    }
    for (int which = 0; which < 2; ++which) {
      const core::Pose2 s = which == 0 ? poses[j] : truth;
      const auto r = core::alignIcp<2>(icp_pts, core::FieldIcpTarget{m.field(), m.map(), nullptr},
                                       s.toIsometry(), config.icp);
      const core::Pose2 rp = core::Pose2::fromIsometry(r.transform);
      std::printf("  icp from %s: -> %s vs run, %s vs ref; inl %.2f rms %.4f it %d\n",
                  which == 0 ? "run" : "ref", diff(rp, poses[j]).c_str(), diff(rp, truth).c_str(),
                  r.inlier_ratio, r.rms_residual, r.iterations);
    }
    // Picture: map points (black, normals grey), scan at tracked pose (red), at run pose (green).
    const int W = static_cast<int>(2 * half / res);
    io::RgbImage img(W, W);
    const core::Pose2 c = poses[j];
    auto px = [&](const Eigen::Vector2d& w, int& x, int& y) {
      x = static_cast<int>((w.x() - c.x + half) / res);
      y = static_cast<int>((half - (w.y() - c.y)) / res);
    };
    for (const auto& p : m.map().points()) {
      int x, y, x2, y2;
      px(p.position, x, y);
      px(p.position + 0.1 * p.normal, x2, y2);
      img.line(x, y, x2, y2, {150, 150, 150});
      img.disc(x, y, 2, {0, 0, 0});
    }
    for (const auto& q : sp.points) {
      int x, y;
      px(poses[j].transform(q), x, y);
      img.disc(x, y, 1, {0, 180, 0});
      px(up.pose.transform(q), x, y);
      img.disc(x, y, 1, {230, 0, 0});
    }
    int x, y;
    px({c.x, c.y}, x, y);
    img.disc(x, y, 4, {0, 0, 255});
    io::writePng(out + "_" + name + "_" + std::to_string(j) + ".png", img);
  }
  return 0;
}
