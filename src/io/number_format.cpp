#include "sparse_nav/io/number_format.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace sparse_nav::io {

std::string formatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[32];  // the longest shortest form is 24 characters ("-2.2250738585072014e-308")
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return std::string(buffer, result.ptr);
}

bool parseDouble(std::string_view text, double& value) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '-' || text.front() == '+')) return false;  // "+-1"
  }
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec == std::errc::result_out_of_range && result.ptr == end) {
    // from_chars leaves `value` untouched here; strtod gives the +-inf or 0 that 1e999 or 1e-999
    // mean. They are readings, not syntax errors. (Only this rare path depends on the locale.)
    value = std::strtod(std::string(text).c_str(), nullptr);
    return true;
  }
  return result.ec == std::errc() && result.ptr == end && !text.empty();
}

}  // namespace sparse_nav::io
