// libFuzzer target for the log readers (built by fuzz/CMakeLists.txt, run by scripts/fuzz.sh): any
// input must either parse or throw core::InputError. A crash, a sanitizer report or any other
// exception is a bug.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/log_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    auto reader = sparse_nav::io::openLogFromString(
        std::string(reinterpret_cast<const char*>(data), size), "fuzz.log");
    sparse_nav::io::LogRecord record;
    std::size_t scans = 0;
    while (reader->next(record)) {
      // What the readers promise about every record they return (see log_reader.hpp).
      const auto& scan = record.scan;
      const bool valid = !scan.ranges.empty() && std::isfinite(scan.stamp) &&
                         std::isfinite(scan.angle_min) && std::isfinite(scan.angle_increment) &&
                         scan.range_max > 0.0 && scan.laser_in_base.isFinite() &&
                         (!record.has_odometry || record.odometry.isFinite()) &&
                         (!record.has_logged_pose || record.logged_pose.isFinite()) &&
                         record.index == scans++ && record.line > 0;
      if (!valid) __builtin_trap();
    }
    if (scans != reader->stats().scans) __builtin_trap();
  } catch (const sparse_nav::core::InputError& e) {
    // Rejected input, the usual outcome. The message must still be one line naming the file.
    const std::string what = e.what();
    if (what.rfind("fuzz.log", 0) != 0 || what.find('\n') != std::string::npos) __builtin_trap();
  }
  return 0;
}
