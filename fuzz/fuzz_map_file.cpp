// libFuzzer target for the map file reader (fuzz/CMakeLists.txt). Each input is tried twice: as it
// is (exercising magic, version, size and CRC checks), and with its last 4 bytes replaced by the
// correct CRC, so that mutations also reach the count and content checks behind the checksum, which
// a fuzzer could otherwise never get past. InputError is the only acceptable failure; any accepted
// input of the newest version must re-serialize to exactly the same bytes (the format has one
// encoding per map); an accepted older version (1) must re-serialize to a newest-version file
// that reads back to the same bytes again. The corpus holds both versions, and version 2 files
// with a graph section (recorded scans of both input kinds, loops, a robot pose).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/crc32.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace {

void check(const std::string& bytes) {
  try {
    namespace io = sparse_nav::io;
    const io::MapFile file = io::deserializeMapFile(bytes, "fuzz");
    const std::string again = io::serializeMapFile(file);
    if (file.version == io::kMapFileVersion && again != bytes) std::abort();
    if (io::serializeMapFile(io::deserializeMapFile(again, "fuzz again")) != again) std::abort();
  } catch (const sparse_nav::core::InputError&) {
    // Refused with a reason: the expected outcome for almost every input.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  check(bytes);
  if (bytes.size() >= 4) {
    const std::uint32_t crc = sparse_nav::io::crc32(bytes.data(), bytes.size() - 4);
    for (int i = 0; i < 4; ++i) bytes[bytes.size() - 4 + i] = static_cast<char>(crc >> (8 * i));
    check(bytes);
  }
  return 0;
}
