#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320: the one of zlib, PNG and gzip), written
// here so that the map file format does not tie its checksum to a library.

#include <cstddef>
#include <cstdint>

namespace sparse_nav::io {

/// CRC of `size` bytes at `data`. Chain calls by passing the previous result as `crc`;
/// crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace sparse_nav::io
