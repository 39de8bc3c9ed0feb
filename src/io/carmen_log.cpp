#include "sparse_nav/io/carmen_log.hpp"

#include <cmath>
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::io {
namespace {

using core::Pose2;

enum class ScanType { kFlaser, kRobotLaser, kRawLaser };

const char* messageName(ScanType type) {
  switch (type) {
    case ScanType::kFlaser:
      return "FLASER";
    case ScanType::kRobotLaser:
      return "ROBOTLASER1";
    case ScanType::kRawLaser:
      return "RAWLASER1";
  }
  return "";
}

bool isMessageName(std::string_view word) {
  if (word.empty() || word[0] < 'A' || word[0] > 'Z') return false;
  for (const char c : word) {
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::string_view firstWord(std::string_view line) {
  const std::size_t begin = line.find_first_not_of(" \t\r\v\f");
  if (begin == std::string_view::npos) return {};
  const std::size_t end = line.find_first_of(" \t\r\v\f", begin);
  return line.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin);
}

struct OdomSample {
  double stamp = 0.0;
  Pose2 pose;
};

Pose2 interpolate(const Pose2& a, const Pose2& b, double f) {
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
          core::normalizeAngle(a.yaw + f * core::normalizeAngle(b.yaw - a.yaw))};
}

class CarmenReader : public LogReader {
 public:
  CarmenReader(std::unique_ptr<LineSource> lines, ScanType type, bool odometry_from_odom_lines)
      : lines_(std::move(lines)), type_(type), needs_odom_(odometry_from_odom_lines) {}

  bool next(LogRecord& out) override {
    while (resolved_ == 0) {
      if (at_end_) return false;
      if (!readLine()) {
        at_end_ = true;
        resolveRemaining();
      }
    }
    out = std::move(queue_.front());
    queue_.pop_front();
    --resolved_;
    ++stats_.scans;
    return true;
  }

  const LogReaderStats& stats() const override { return stats_; }
  std::string formatName() const override { return std::string("CARMEN ") + messageName(type_); }

 private:
  /// Handles one line; false at the end of the file.
  bool readLine() {
    std::string_view line;
    if (!lines_->next(line)) return false;
    ++stats_.lines;
    if (isBlankOrComment(line)) {
      ++stats_.ignored_lines;
      return true;
    }
    const std::string_view word = firstWord(line);
    if (!isMessageName(word)) {
      lines_->fail("expected a CARMEN message name, got '" + printable(word) + "'");
    }
    if (word == messageName(type_)) {
      fields_.split(line, *lines_, std::string(word));
      LogRecord record;
      record.index = scan_index_++;
      record.line = lines_->lineNumber();
      if (type_ == ScanType::kFlaser) {
        parseFlaser(record);
      } else {
        parseLaserMessage(record);
      }
      queue_.push_back(std::move(record));
      if (!needs_odom_) ++resolved_;
    } else if (word == "ODOM") {
      fields_.split(line, *lines_, "ODOM");
      parseOdom();
    } else if (word == "PARAM") {
      fields_.split(line, *lines_, "PARAM");
      parseParam();
    } else {
      ++stats_.ignored_lines;
    }
    return true;
  }

  /// Reads ranges [first, first + n) of fields_ into scan.ranges.
  void readRanges(std::size_t first, std::size_t n, core::LaserScan& scan) {
    scan.ranges.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      double r = 0.0;
      if (!parseDouble(fields_[first + i], r)) {
        fields_.fail("range " + std::to_string(i) + " '" + printable(fields_[first + i]) +
                     "' is not a number");
      }
      scan.ranges[i] = static_cast<float>(r);  // NaN, inf, negatives stay for the SLAM filter
    }
  }

  std::size_t beamCount(std::size_t i) const {
    const long long n = fields_.integer(i, "beam count");
    if (n < 1 || n > kCarmenMaxBeams) {
      fields_.fail("beam count " + std::to_string(n) + " is out of range (1.." +
                   std::to_string(kCarmenMaxBeams) + ")");
    }
    return static_cast<std::size_t>(n);
  }

  Pose2 pose(std::size_t i, const char* what) const {
    const std::string name(what);
    return {fields_.finite(i, (name + " x").c_str()), fields_.finite(i + 1, (name + " y").c_str()),
            fields_.finite(i + 2, (name + " theta").c_str())};
  }

  /// Stamp of the scan whose ipc_timestamp is at field i, or none for untimed FLASER logs.
  double scanStamp(std::optional<std::size_t> i, std::size_t index) {
    const bool timed = i.has_value();
    if (!stamps_known_) {
      stamps_known_ = true;
      timed_ = timed;
    } else if (timed != timed_) {
      fields_.fail(timed_ ? "no timestamps, but earlier scans have them (cut line?)"
                          : "timestamps, but earlier scans have none");
    }
    if (!timed) return static_cast<double>(index) * kCarmenNoTimestampPeriod;
    const double stamp = fields_.finite(*i, "ipc_timestamp");
    fields_.number(*i + 2, "logger_timestamp");
    return stamp;
  }

  void parseFlaser(LogRecord& record) {
    core::LaserScan& scan = record.scan;
    const std::size_t n = beamCount(1);
    const std::size_t available = fields_.size() - 2;
    if (available < n) {
      fields_.fail("expected " + std::to_string(n) + " ranges, got " + std::to_string(available));
    }
    const std::size_t tail = available - n;
    if (tail != 6 && tail != 9) {
      fields_.fail(
          "expected 6 pose fields and an optional 'ipc_timestamp hostname "
          "logger_timestamp' after the " +
          std::to_string(n) + " ranges, got " + std::to_string(tail) + " fields");
    }
    readRanges(2, n, scan);
    const std::size_t p = 2 + n;
    record.logged_pose = pose(p, "pose");
    record.has_logged_pose = true;
    record.odometry = pose(p + 3, "odometry");
    record.has_odometry = true;
    scan.stamp =
        scanStamp(tail == 9 ? std::optional<std::size_t>(p + 6) : std::nullopt, record.index);
    if (n == 1) {
      scan.angle_min = 0.0;
      scan.angle_increment = 0.0;
    } else {
      scan.angle_min = -M_PI / 2.0;
      scan.angle_increment = (n == 180 || n == 360) ? M_PI / static_cast<double>(n)
                                                    : M_PI / static_cast<double>(n - 1);
    }
    scan.range_min = 0.0;
    scan.range_max = front_laser_max_;
    scan.laser_in_base = Pose2(front_laser_offset_, 0.0, 0.0);
  }

  /// ROBOTLASER1 and RAWLASER1: a laser configuration, ranges, remissions, then a tail.
  void parseLaserMessage(LogRecord& record) {
    core::LaserScan& scan = record.scan;
    scan.angle_min = fields_.finite(2, "start_angle");
    fields_.finite(3, "field_of_view");
    scan.angle_increment = fields_.finite(4, "angular_resolution");
    scan.range_max = fields_.finite(5, "maximum_range");
    if (scan.range_max <= 0.0) fields_.fail("maximum_range must be positive");
    scan.range_min = 0.0;
    fields_.number(1, "laser_type");
    fields_.number(6, "accuracy");
    fields_.number(7, "remission_mode");
    const std::size_t n = beamCount(8);
    const std::size_t available = fields_.size() - 9;
    if (available < n + 1) {
      fields_.fail("expected " + std::to_string(n) + " ranges and a remission count, got " +
                   std::to_string(available) + " fields");
    }
    readRanges(9, n, scan);
    const long long m = fields_.integer(9 + n, "remission count");
    const std::size_t after = available - n - 1;
    if (m < 0 || static_cast<unsigned long long>(m) > after) {
      fields_.fail("remission count " + std::to_string(m) + " does not fit the " +
                   std::to_string(after) + " fields left");
    }
    const std::size_t rem = 10 + n;
    for (std::size_t i = 0; i < static_cast<std::size_t>(m); ++i) {
      fields_.number(rem + i, "remission");
    }
    const std::size_t t = rem + static_cast<std::size_t>(m);
    const std::size_t tail = fields_.size() - t;
    const std::size_t expected = type_ == ScanType::kRobotLaser ? 14 : 3;
    if (tail != expected) {
      fields_.fail("expected " + std::to_string(expected) + " fields after the " +
                   std::to_string(m) + " remissions, got " + std::to_string(tail));
    }
    if (type_ == ScanType::kRobotLaser) {
      const Pose2 laser = pose(t, "laser pose");
      record.odometry = pose(t + 3, "robot pose");
      record.has_odometry = true;
      for (std::size_t i = t + 6; i < t + 11; ++i) fields_.number(i, "velocity or safety field");
      scan.laser_in_base = record.odometry.inverse() * laser;
      scan.stamp = scanStamp(t + 11, record.index);
    } else {
      scan.laser_in_base = Pose2(front_laser_offset_, 0.0, 0.0);
      scan.stamp = scanStamp(t, record.index);
    }
  }

  void parseOdom() {
    ++stats_.odometry_lines;
    const std::size_t count = fields_.size() - 1;
    if (count != 6 && count != 9) {
      fields_.fail(
          "expected 'x y theta tv rv accel' and an optional 'ipc_timestamp hostname "
          "logger_timestamp', got " +
          std::to_string(count) + " fields");
    }
    OdomSample odom;
    odom.pose = pose(1, "pose");
    for (std::size_t i = 4; i < 7; ++i) fields_.number(i, "velocity");
    if (count == 9) {
      odom.stamp = fields_.finite(7, "ipc_timestamp");
      fields_.number(9, "logger_timestamp");
    } else if (needs_odom_) {
      fields_.fail("no timestamp to match the scans with");
    }
    if (needs_odom_) resolveUpTo(odom);
  }

  void parseParam() {
    if (fields_.size() < 3) {
      ++stats_.ignored_lines;
      return;
    }
    const std::string_view name = fields_[1];
    if (name == "robot_frontlaser_offset") {
      front_laser_offset_ = fields_.finite(2, "robot_frontlaser_offset");
    } else if (name == "robot_front_laser_max") {
      const double value = fields_.finite(2, "robot_front_laser_max");
      if (value <= 0.0) fields_.fail("robot_front_laser_max must be positive");
      front_laser_max_ = value;
    } else {
      ++stats_.ignored_lines;
    }
  }

  /// Gives the waiting scans stamped up to `odom` their odometry, then remembers `odom`.
  void resolveUpTo(const OdomSample& odom) {
    while (resolved_ < queue_.size()) {
      LogRecord& record = queue_[resolved_];
      const double t = record.scan.stamp;
      if (t > odom.stamp) break;
      if (!last_odom_) {
        record.odometry = odom.pose;  // before the first ODOM: the nearest one
      } else if (t <= last_odom_->stamp || odom.stamp <= last_odom_->stamp) {
        record.odometry = last_odom_->pose;  // out-of-order stamps: the latest before
      } else {
        const double f = (t - last_odom_->stamp) / (odom.stamp - last_odom_->stamp);
        record.odometry = interpolate(last_odom_->pose, odom.pose, f);
      }
      record.has_odometry = true;
      ++resolved_;
    }
    last_odom_ = odom;
  }

  /// At the end of the log: scans after the last ODOM get the latest one.
  void resolveRemaining() {
    for (; resolved_ < queue_.size(); ++resolved_) {
      LogRecord& record = queue_[resolved_];
      record.has_odometry = last_odom_.has_value();
      if (last_odom_) record.odometry = last_odom_->pose;
    }
  }

  std::unique_ptr<LineSource> lines_;
  const ScanType type_;
  const bool needs_odom_;  ///< scans take their odometry from ODOM lines
  Fields fields_;
  LogReaderStats stats_;
  std::deque<LogRecord> queue_;  ///< scans read but not returned, in log order
  std::size_t resolved_ = 0;     ///< the first resolved_ scans of queue_ are complete
  std::optional<OdomSample> last_odom_;
  std::size_t scan_index_ = 0;
  bool at_end_ = false;
  bool stamps_known_ = false;
  bool timed_ = false;
  double front_laser_offset_ = 0.0;
  double front_laser_max_ = kCarmenDefaultRangeMax;
};

}  // namespace

bool looksLikeCarmen(std::string_view first_content_line) {
  return isMessageName(firstWord(first_content_line));
}

std::unique_ptr<LogReader> makeCarmenReader(std::unique_ptr<LineSource> lines,
                                            const LineSurvey& survey) {
  ScanType type = ScanType::kFlaser;
  if (survey.count("FLASER") > 0) {
    type = ScanType::kFlaser;
  } else if (survey.count("ROBOTLASER1") > 0) {
    type = ScanType::kRobotLaser;
  } else if (survey.count("RAWLASER1") > 0) {
    type = ScanType::kRawLaser;
  } else {
    throw core::InputError(
        lines->name() + ": no scans: no FLASER, ROBOTLASER1 or RAWLASER1 lines in this CARMEN log");
  }
  const bool from_odom = type == ScanType::kRawLaser && survey.count("ODOM") > 0;
  return std::make_unique<CarmenReader>(std::move(lines), type, from_odom);
}

}  // namespace sparse_nav::io
