// The format-independent entry points: open, survey, recognise the format, hand over.

#include "sparse_nav/io/log_reader.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/carmen_log.hpp"
#include "sparse_nav/io/exp1_log.hpp"
#include "sparse_nav/io/line_source.hpp"

namespace sparse_nav::io {
namespace {

/// See log_reader.hpp, "no-return readings": a reading that is range_max at float32 precision
/// becomes the next float above range_max, so every consumer reads it as >= range_max.
class NoReturnAtRangeMax : public LogReader {
 public:
  explicit NoReturnAtRangeMax(std::unique_ptr<LogReader> inner) : inner_(std::move(inner)) {}
  bool next(LogRecord& out) override {
    if (!inner_->next(out)) return false;
    const double range_max = out.scan.range_max;
    const float as_float = static_cast<float>(range_max);
    if (std::isfinite(range_max) && static_cast<double>(as_float) < range_max) {
      const float above = std::nextafter(as_float, std::numeric_limits<float>::infinity());
      for (float& r : out.scan.ranges)
        if (r == as_float) r = above;
    }
    return true;
  }
  const LogReaderStats& stats() const override { return inner_->stats(); }
  std::string formatName() const override { return inner_->formatName(); }

 private:
  std::unique_ptr<LogReader> inner_;
};

std::unique_ptr<LogReader> openFormat(std::unique_ptr<LineSource> lines);

std::unique_ptr<LogReader> openLines(std::unique_ptr<LineSource> lines) {
  return std::make_unique<NoReturnAtRangeMax>(openFormat(std::move(lines)));
}

std::unique_ptr<LogReader> openFormat(std::unique_ptr<LineSource> lines) {
  // One full pass first: it finds empty and truncated files now, and tells the CARMEN reader
  // which scan messages the log holds.
  const LineSurvey survey = surveyLines(*lines);
  if (survey.content_lines == 0) {
    throw core::InputError(lines->name() + ": no scans: the log is empty or holds only comments");
  }
  if (looksLikeCarmen(survey.first_content_line)) {
    return makeCarmenReader(std::move(lines), survey);
  }
  if (looksLikeExp1(survey.first_content_line)) return makeExp1Reader(std::move(lines));
  throw core::InputError(lines->name() + ": unknown log format (first line: '" +
                         printable(survey.first_content_line) +
                         "'); expected a CARMEN log or a CoreSLAM exp1.dat");
}

}  // namespace

std::unique_ptr<LogReader> openLog(const std::string& path) {
  return openLines(openFileLines(path));
}

std::unique_ptr<LogReader> openLogFromString(std::string content, std::string name) {
  return openLines(stringLines(std::move(content), std::move(name)));
}

}  // namespace sparse_nav::io
