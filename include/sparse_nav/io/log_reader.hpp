#pragma once
// Reading recorded laser logs (CARMEN .log/.clf, CoreSLAM exp1.dat) one scan at a time.
//
// openLog() recognises the format from the content, not the file name, and decompresses gzip
// transparently. It reads the whole file once before returning (lines are streamed, not kept), so
// a missing, empty, comment-only, truncated or unrecognised file fails there, with one line that
// names the file. Errors inside a record are thrown by next() as "file:line: message".
// All errors are core::InputError.
//
// No-return readings: loggers write "no return" as the maximum range (exp1.dat's 0 mm becomes
// 5.6 m, SICK logs write 80+ m). Ranges are float32 and range_max a double, and float32 may
// round the maximum down (5.6 -> 5.5999999), which would turn every no-return into a return at
// the maximum range. So a reading equal to range_max at float32 precision is stored as the next
// float above range_max: it is >= range_max, a no-return, for the core (double range_max) and
// for a LaserScan consumer (float32 range_max) alike.

#include <cstddef>
#include <memory>
#include <string>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::io {

struct LogRecord {
  std::size_t index = 0;  ///< 0-based scan index in log order
  std::size_t line = 0;   ///< 1-based line number of the scan in the file
  /// Ranges in metres as logged: NaN, inf and negative values are kept for the SLAM's filter.
  core::LaserScan scan;
  bool has_odometry = false;  ///< odometry pose of the robot base at scan time (odom frame)
  core::Pose2 odometry;
  /// The log's own "pose" field. For CARMEN corrected logs this is the reference trajectory:
  /// a SLAM must never read it.
  bool has_logged_pose = false;
  core::Pose2 logged_pose;
};

struct LogReaderStats {
  std::size_t lines = 0;           ///< lines read so far, of any kind
  std::size_t scans = 0;           ///< records returned so far
  std::size_t odometry_lines = 0;  ///< odometry-only messages (CARMEN ODOM) read so far
  std::size_t ignored_lines = 0;   ///< comments, blank lines, unused message types and PARAMs
};

class LogReader {
 public:
  virtual ~LogReader() = default;
  /// The next scan; false at the clean end of the log. Throws core::InputError.
  virtual bool next(LogRecord& out) = 0;
  virtual const LogReaderStats& stats() const = 0;
  /// "CARMEN" or "exp1" (CoreSLAM), with the scan message used, e.g. "CARMEN FLASER".
  virtual std::string formatName() const = 0;
};

/// Opens a log file (plain or gzip) and recognises its format from its content.
std::unique_ptr<LogReader> openLog(const std::string& path);
/// The same for a log held in memory; `name` stands for the file name in messages.
std::unique_ptr<LogReader> openLogFromString(std::string content, std::string name);

}  // namespace sparse_nav::io
