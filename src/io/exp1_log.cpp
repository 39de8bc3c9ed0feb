#include "sparse_nav/io/exp1_log.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace sparse_nav::io {
namespace {

constexpr double kMetresPerTick = 2.0 * M_PI * kExp1WheelRadius / kExp1TicksPerRevolution;
// URG-04LX protocol geometry (see the header).
constexpr double kStepAngle = 2.0 * M_PI / 1024.0;
constexpr int kFrontStep = 384;
constexpr int kFirstStep = 44;

class Exp1Reader : public LogReader {
 public:
  explicit Exp1Reader(std::unique_ptr<LineSource> lines) : lines_(std::move(lines)) {}

  bool next(LogRecord& out) override {
    std::string_view line;
    for (;;) {
      if (!lines_->next(line)) return false;
      ++stats_.lines;
      if (!isBlankOrComment(line)) break;
      ++stats_.ignored_lines;
    }
    fields_.split(line, *lines_, "");
    if (fields_.size() != kExp1Fields) {
      fields_.fail("expected " + std::to_string(kExp1Fields) +
                   " fields (timestamp, ?, 2 wheel ticks, 20 sensor fields, " +
                   std::to_string(kExp1Beams) + " ranges, 1 ignored), got " +
                   std::to_string(fields_.size()));
    }
    out = LogRecord();
    out.index = stats_.scans;
    out.line = lines_->lineNumber();
    const long long stamp_us = fields_.integer(0, "timestamp");
    const long long left = fields_.integer(2, "left wheel ticks");
    const long long right = fields_.integer(3, "right wheel ticks");
    fields_.number(1, "field 2");
    for (std::size_t i = 4; i < kExp1FirstRange; ++i) fields_.number(i, "sensor field");

    core::LaserScan& scan = out.scan;
    scan.stamp = static_cast<double>(stamp_us) * 1e-6;
    scan.angle_increment = kStepAngle;
    scan.angle_min =
        static_cast<double>(kFirstStep + static_cast<int>(kExp1DetectionMargin) - kFrontStep) *
        kStepAngle;
    scan.range_min = kExp1RangeMin;
    scan.range_max = kExp1RangeMax;
    scan.laser_in_base = core::Pose2(kExp1LaserX, 0.0, 0.0);
    const std::size_t used = kExp1Beams - 2 * kExp1DetectionMargin;
    scan.ranges.resize(used);
    for (std::size_t j = 0; j < kExp1Beams; ++j) {
      const std::size_t field = kExp1FirstRange + j;
      double mm = 0.0;
      if (!parseDouble(fields_[field], mm)) {
        fields_.fail("range " + std::to_string(j) + " '" + printable(fields_[field]) +
                     "' is not a number");
      }
      if (j < kExp1DetectionMargin || j >= kExp1Beams - kExp1DetectionMargin) continue;
      scan.ranges[j - kExp1DetectionMargin] =
          mm == 0.0 ? static_cast<float>(kExp1RangeMax) : static_cast<float>(mm * 1e-3);
    }

    integrateOdometry(left, right);
    out.has_odometry = true;
    out.odometry = pose_;
    ++stats_.scans;
    return true;
  }

  const LogReaderStats& stats() const override { return stats_; }
  std::string formatName() const override { return "exp1"; }

 private:
  void integrateOdometry(long long left, long long right) {
    if (have_ticks_) {
      // Differences in double: ticks near the int64 limits must not overflow.
      const double dl = (static_cast<double>(left) - static_cast<double>(left_)) * kMetresPerTick;
      const double dr = (static_cast<double>(right) - static_cast<double>(right_)) * kMetresPerTick;
      const double ds = 0.5 * (dl + dr);
      const double dyaw = (dr - dl) / (2.0 * kExp1HalfAxle);
      // Midpoint heading: exact for arcs to second order, unlike the heading before the step.
      const double mid = pose_.yaw + 0.5 * dyaw;
      pose_.x += ds * std::cos(mid);
      pose_.y += ds * std::sin(mid);
      pose_.yaw = core::normalizeAngle(pose_.yaw + dyaw);
    }
    have_ticks_ = true;
    left_ = left;
    right_ = right;
  }

  std::unique_ptr<LineSource> lines_;
  Fields fields_;
  LogReaderStats stats_;
  bool have_ticks_ = false;
  long long left_ = 0;
  long long right_ = 0;
  core::Pose2 pose_;
};

}  // namespace

bool looksLikeExp1(std::string_view first_content_line) {
  constexpr std::size_t kMinNumericFields = 600;
  std::size_t numeric = 0;
  std::size_t i = 0;
  const std::string_view line = first_content_line;
  bool first = true;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t begin = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i == begin) break;
    const std::string_view token = line.substr(begin, i - begin);
    if (first) {
      long long stamp = 0;
      if (!parseInteger(token, stamp)) return false;
      first = false;
    }
    double value = 0.0;
    if (parseDouble(token, value)) ++numeric;
  }
  return numeric >= kMinNumericFields;
}

std::unique_ptr<LogReader> makeExp1Reader(std::unique_ptr<LineSource> lines) {
  return std::make_unique<Exp1Reader>(std::move(lines));
}

}  // namespace sparse_nav::io
