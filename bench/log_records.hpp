#pragma once
// A whole log in memory for the kidnap benchmarks (bench/kidnap, bench/kidnap_probe): each
// record's scan, its odometry (if any) and the pose the log itself gives (the reference's, for a
// *-corrected log).
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::bench {

struct LogRecords {
  std::vector<core::LaserScan> scans;
  std::vector<std::optional<core::Pose2>> odometry;
  std::vector<core::Pose2> logged;
};

inline LogRecords readLogRecords(const std::string& path) {
  LogRecords log;
  auto reader = io::openLog(path);
  io::LogRecord r;
  while (reader->next(r)) {
    log.scans.push_back(r.scan);
    log.odometry.push_back(r.has_odometry ? std::optional<core::Pose2>(r.odometry) : std::nullopt);
    log.logged.push_back(r.logged_pose);
  }
  return log;
}

}  // namespace sparse_nav::bench
