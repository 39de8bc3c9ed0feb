// libFuzzer target for the places file parser (io/places.hpp). InputError with a "fuzz:LINE:"
// prefix is the only acceptable failure; an accepted file must hold only valid names and finite
// numbers.

#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/places.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sparse_nav::io::Places places = sparse_nav::io::parsePlaces(text, "fuzz");
    for (const auto& [name, pose] : places) {
      if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) std::abort();
      if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.yaw))
        std::abort();
    }
  } catch (const sparse_nav::core::InputError& e) {
    if (std::string(e.what()).rfind("fuzz:", 0) != 0) std::abort();
  }
  return 0;
}
