#pragma once
// Line-by-line access to text logs (plain or gzip) and field splitting with file:line errors.
// Shared by the log readers; every failure is a core::InputError naming the file and line.

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>
#include "sparse_nav/io/number_format.hpp"

namespace sparse_nav::io {

/// A rewindable sequence of text lines. Lines are returned without "\n" or "\r\n".
class LineSource {
 public:
  /// Longest accepted line. Real logs stay below 100 KB a line; anything longer is not a log
  /// (e.g. a binary file) and would otherwise make us buffer the whole input.
  static constexpr std::size_t kMaxLineLength = std::size_t{1} << 20;

  virtual ~LineSource() = default;
  /// Next line, valid until the following call; false at the end. Throws on read errors and on
  /// a gzip stream that ends early.
  virtual bool next(std::string_view& line) = 0;
  /// Starts again at the first line.
  virtual void rewind() = 0;

  /// 1-based number of the line last returned by next() (0 before the first).
  std::size_t lineNumber() const { return line_number_; }
  const std::string& name() const { return name_; }

  /// Throws InputError "name:line: message" for the line last returned.
  [[noreturn]] void fail(const std::string& message) const;

 protected:
  explicit LineSource(std::string name) : name_(std::move(name)) {}
  std::size_t line_number_ = 0;

 private:
  std::string name_;
};

/// Opens a file for reading; gzip is decompressed transparently (zlib also reads plain files).
std::unique_ptr<LineSource> openFileLines(const std::string& path);
/// Lines of an in-memory text; `name` is used in error messages.
std::unique_ptr<LineSource> stringLines(std::string content, std::string name);

/// What a first pass over a whole log found; lets the readers choose a format and scan type, and
/// report empty or truncated logs when they are opened instead of half-way through.
struct LineSurvey {
  std::string first_content_line;  ///< first line that is neither blank nor a '#' comment
  std::size_t content_lines = 0;
  /// How often each leading word occurs (only words of letters, digits and '_' of up to 32
  /// characters; at most 256 distinct words are kept so garbage input cannot grow this).
  std::map<std::string, std::size_t, std::less<>> first_word_counts;
  std::size_t count(std::string_view word) const;
};
/// Reads `lines` to the end, then rewinds it.
LineSurvey surveyLines(LineSource& lines);

/// True for lines a log reader skips: empty, whitespace only, or starting with '#'.
bool isBlankOrComment(std::string_view line);

/// The whitespace-separated fields of one line, with number parsing that reports errors as
/// "file:line: <context>: <what> 'token' is not a number".
class Fields {
 public:
  /// Splits `line`; `context` (e.g. "FLASER") prefixes error messages, may be empty.
  void split(std::string_view line, const LineSource& source, std::string context);

  std::size_t size() const { return fields_.size(); }
  std::string_view operator[](std::size_t i) const { return fields_[i]; }

  /// Field i as a double; "nan", "inf" are accepted (range readings may hold them).
  double number(std::size_t i, const char* what) const;
  /// Field i as a finite double.
  double finite(std::size_t i, const char* what) const;
  /// Field i as a decimal integer.
  long long integer(std::size_t i, const char* what) const;

  /// Throws InputError "file:line: context: message".
  [[noreturn]] void fail(const std::string& message) const;

 private:
  std::vector<std::string_view> fields_;
  const LineSource* source_ = nullptr;
  std::string context_;
};

/// `text` for an error message: at most `max` characters (then "..."), with control and
/// non-ASCII bytes shown as '?', so a garbage line still gives a one-line, readable message.
std::string printable(std::string_view text, std::size_t max = 40);

/// Parses a whole token as a double (C locale, no hex); false if it is not a number.

/// Parses a whole token as a decimal integer; false if it is not one or out of range.
bool parseInteger(std::string_view token, long long& value);

}  // namespace sparse_nav::io
