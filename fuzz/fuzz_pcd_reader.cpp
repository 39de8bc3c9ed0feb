// libFuzzer target for the PCD reader (io/pcd.hpp). InputError with a "fuzz: " prefix is the
// only acceptable failure; an accepted cloud must hold exactly WIDTH * HEIGHT points, and the
// reader must never allocate more than the input can hold (ASan's rss limit catches that).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const sparse_nav::io::PcdCloud cloud = sparse_nav::io::parsePcd(bytes, "fuzz");
    if (cloud.points.size() != cloud.width * cloud.height) std::abort();
    if (cloud.binary && cloud.points.size() > size) std::abort();  // >= 12 bytes per point
  } catch (const sparse_nav::core::InputError& e) {
    if (std::string(e.what()).rfind("fuzz: ", 0) != 0) std::abort();
  }
  return 0;
}
