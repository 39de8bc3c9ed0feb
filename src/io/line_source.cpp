#include "sparse_nav/io/line_source.hpp"

#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::io {
namespace {

using core::InputError;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view stripCarriageReturn(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

/// Splits buffered text into lines. Subclasses refill the buffer; this class owns the line
/// numbering and the line length limit so both sources behave the same.
class BufferedLineSource : public LineSource {
 public:
  bool next(std::string_view& line) override {
    for (;;) {
      const std::size_t newline = buffer_.find('\n', pos_);
      if (newline != std::string::npos) {
        line = stripCarriageReturn(std::string_view(buffer_).substr(pos_, newline - pos_));
        pos_ = newline + 1;
        ++line_number_;
        return true;
      }
      if (buffer_.size() - pos_ > kMaxLineLength) {
        ++line_number_;
        fail("line is longer than " + std::to_string(kMaxLineLength) + " bytes; not a text log");
      }
      if (at_end_) {
        if (pos_ == buffer_.size()) return false;
        // The last line has no newline; accept it (the parsers check it is complete).
        line = stripCarriageReturn(std::string_view(buffer_).substr(pos_));
        pos_ = buffer_.size();
        ++line_number_;
        return true;
      }
      buffer_.erase(0, pos_);
      pos_ = 0;
      at_end_ = !refill(buffer_);
    }
  }

 protected:
  using LineSource::LineSource;
  /// Appends more text to `buffer`; false (and nothing appended) at the end of the input.
  virtual bool refill(std::string& buffer) = 0;
  void resetBuffer() {
    buffer_.clear();
    pos_ = 0;
    at_end_ = false;
    line_number_ = 0;
  }

 private:
  std::string buffer_;
  std::size_t pos_ = 0;
  bool at_end_ = false;
};

class StringLineSource : public BufferedLineSource {
 public:
  StringLineSource(std::string content, std::string name)
      : BufferedLineSource(std::move(name)), content_(std::move(content)) {}
  void rewind() override {
    resetBuffer();
    offset_ = 0;
  }

 protected:
  bool refill(std::string& buffer) override {
    if (offset_ >= content_.size()) return false;
    const std::size_t n = std::min(kChunk, content_.size() - offset_);
    buffer.append(content_, offset_, n);
    offset_ += n;
    return true;
  }

 private:
  // Chunked like a file so tests and the fuzzer exercise the same refill paths.
  static constexpr std::size_t kChunk = 1 << 16;
  std::string content_;
  std::size_t offset_ = 0;
};

class GzFileLineSource : public BufferedLineSource {
 public:
  GzFileLineSource(gzFile file, std::string name)
      : BufferedLineSource(std::move(name)), file_(file) {}
  ~GzFileLineSource() override { gzclose(file_); }
  GzFileLineSource(const GzFileLineSource&) = delete;
  GzFileLineSource& operator=(const GzFileLineSource&) = delete;

  void rewind() override {
    if (gzrewind(file_) != 0) fail("cannot rewind: " + errorText());
    resetBuffer();
  }

 protected:
  bool refill(std::string& buffer) override {
    char chunk[1 << 16];
    const int n = gzread(file_, chunk, sizeof chunk);
    if (n < 0) failRead();
    if (n == 0) {
      // zlib reports a gzip stream cut short only here, as Z_BUF_ERROR at the end.
      int code = Z_OK;
      gzerror(file_, &code);
      if (code != Z_OK && code != Z_STREAM_END) failRead();
      return false;
    }
    buffer.append(chunk, static_cast<std::size_t>(n));
    return true;
  }

 private:
  std::string errorText() const {
    int code = Z_OK;
    const char* text = gzerror(file_, &code);
    if (code == Z_ERRNO) return std::strerror(errno);
    return text != nullptr && *text != '\0' ? text : "read error";
  }
  [[noreturn]] void failRead() const {
    throw InputError(name() + ": truncated or corrupt file after line " +
                     std::to_string(line_number_) + ": " + errorText());
  }

  gzFile file_;
};

}  // namespace

void LineSource::fail(const std::string& message) const {
  throw InputError(name_ + ":" + std::to_string(line_number_) + ": " + message);
}

std::unique_ptr<LineSource> openFileLines(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) throw InputError(path + ": cannot open: is a directory");
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr) {
    throw InputError(path +
                     ": cannot open: " + (errno != 0 ? std::strerror(errno) : "out of memory"));
  }
  return std::make_unique<GzFileLineSource>(file, path);
}

std::unique_ptr<LineSource> stringLines(std::string content, std::string name) {
  return std::make_unique<StringLineSource>(std::move(content), std::move(name));
}

bool isBlankOrComment(std::string_view line) {
  for (const char c : line) {
    if (isSpace(c)) continue;
    return c == '#';
  }
  return true;
}

std::size_t LineSurvey::count(std::string_view word) const {
  const auto it = first_word_counts.find(word);
  return it == first_word_counts.end() ? 0 : it->second;
}

LineSurvey surveyLines(LineSource& lines) {
  constexpr std::size_t kMaxWordLength = 32;
  constexpr std::size_t kMaxDistinctWords = 256;
  LineSurvey survey;
  std::string_view line;
  while (lines.next(line)) {
    if (isBlankOrComment(line)) continue;
    if (survey.content_lines++ == 0) survey.first_content_line = std::string(line);
    std::size_t begin = 0;
    while (begin < line.size() && isSpace(line[begin])) ++begin;
    std::size_t end = begin;
    bool word = true;
    while (end < line.size() && !isSpace(line[end])) {
      const char c = line[end++];
      word = word && ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                      c == '_');
    }
    if (!word || end - begin > kMaxWordLength) continue;
    const std::string_view first = line.substr(begin, end - begin);
    auto it = survey.first_word_counts.find(first);
    if (it != survey.first_word_counts.end()) {
      ++it->second;
    } else if (survey.first_word_counts.size() < kMaxDistinctWords) {
      survey.first_word_counts.emplace(std::string(first), 1);
    }
  }
  lines.rewind();
  return survey;
}

std::string printable(std::string_view text, std::size_t max) {
  std::string out;
  for (const char c : text.substr(0, max)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (text.size() > max) out += "...";
  return out;
}

bool parseInteger(std::string_view token, long long& value) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') {
    token.remove_prefix(1);
  }
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, value);
  return result.ec == std::errc() && result.ptr == end && !token.empty();
}

void Fields::split(std::string_view line, const LineSource& source, std::string context) {
  fields_.clear();
  source_ = &source;
  context_ = std::move(context);
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > begin) fields_.push_back(line.substr(begin, i - begin));
  }
}

double Fields::number(std::size_t i, const char* what) const {
  if (i >= fields_.size()) fail(std::string("missing ") + what);
  double value = 0.0;
  if (!parseDouble(fields_[i], value)) {
    fail(std::string(what) + " '" + printable(fields_[i]) + "' is not a number");
  }
  return value;
}

double Fields::finite(std::size_t i, const char* what) const {
  const double value = number(i, what);
  if (!std::isfinite(value)) {
    fail(std::string(what) + " '" + printable(fields_[i]) + "' is not finite");
  }
  return value;
}

long long Fields::integer(std::size_t i, const char* what) const {
  if (i >= fields_.size()) fail(std::string("missing ") + what);
  long long value = 0;
  if (!parseInteger(fields_[i], value)) {
    fail(std::string(what) + " '" + printable(fields_[i]) + "' is not an integer");
  }
  return value;
}

void Fields::fail(const std::string& message) const {
  source_->fail(context_.empty() ? message : context_ + ": " + message);
}

}  // namespace sparse_nav::io
