#pragma once
// Byte-level encoding of the map file (io/map_file.hpp), shared by its sections' readers and
// writers (map_file.cpp: header, keyframes, points, free space; map_file_graph.cpp: the record
// of scans and the loop edges). Internal to the io library.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <utility>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/crc32.hpp"

namespace sparse_nav::io::map_file_detail {

// --- encoding: explicit little-endian bytes, independent of the host's layout and endianness ---

/// Into one string (the constructor's expected size reserved), or, with a sink, in chunks of
/// about kChunk bytes handed to the sink as they fill, so that a large file is never whole in
/// memory. The CRC covers every byte either way (finishWithCrc).
class ByteWriter {
 public:
  using Sink = std::function<void(const char*, std::size_t)>;
  static constexpr std::size_t kChunk = std::size_t{1} << 20;

  explicit ByteWriter(std::size_t expected_size) { out_.reserve(expected_size); }
  explicit ByteWriter(Sink sink) : sink_(std::move(sink)) { out_.reserve(kChunk + 4096); }
  void bytes(const char* p, std::size_t n) {
    while (n > 0) {
      const std::size_t piece = sink_ ? std::min(n, kChunk) : n;
      out_.append(p, piece);
      p += piece;
      n -= piece;
      flushIfFull();
    }
  }
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f32(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    u32(bits);
  }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    u64(bits);
  }
  /// With a sink: hands the bytes so far to it once they fill a chunk (callers call it between
  /// records; a record may overshoot the chunk).
  void flushIfFull() {
    if (sink_ && out_.size() >= kChunk) flush();
  }
  /// Appends the CRC-32 of every byte written before it, and flushes to the sink if any.
  void finishWithCrc() {
    u32(crc32(out_.data(), out_.size(), crc_));
    if (sink_) flush();
  }
  /// The bytes (string mode: all of them; with a sink: those not yet flushed).
  std::string& str() { return out_; }

 private:
  void flush() {
    crc_ = crc32(out_.data(), out_.size(), crc_);
    sink_(out_.data(), out_.size());
    out_.clear();
  }

  std::string out_;
  Sink sink_;
  std::uint32_t crc_ = 0;  ///< of the bytes flushed
};

/// Bounds-checked reader: every read past the end is a "truncated" error naming what was being
/// read, so no caller can forget a length check.
class ByteReader {
 public:
  ByteReader(const std::string& bytes, const std::string& name)
      : p_(reinterpret_cast<const unsigned char*>(bytes.data())),
        size_(bytes.size()),
        name_(name) {}

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
  }
  std::uint64_t u64(const char* what) {
    need(8, what);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p_[pos_ + i]) << (8 * i);
    pos_ += 8;
    return v;
  }
  float f32(const char* what) {
    const std::uint32_t bits = u32(what);
    float v;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  double f64(const char* what) {
    const std::uint64_t bits = u64(what);
    double v;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
  }
  std::uint8_t u8(const char* what) {
    need(1, what);
    return p_[pos_++];
  }
  void copy(void* dst, std::size_t n, const char* what) {
    need(n, what);
    if (n > 0) std::memcpy(dst, p_ + pos_, n);
    pos_ += n;
  }

  [[noreturn]] void fail(const std::string& why) const {
    throw core::InputError("map file '" + name_ + "': " + why);
  }

 private:
  void need(std::size_t n, const char* what) const {
    if (remaining() < n) {
      fail("truncated: " + std::to_string(size_) + " bytes end inside the " + what + " at byte " +
           std::to_string(pos_));
    }
  }

  const unsigned char* p_;
  std::size_t size_;
  std::size_t pos_ = 0;
  const std::string& name_;
};

inline constexpr std::size_t kCrcSize = 4;

/// Checks, before anything is allocated, that `count` records of `record_size` bytes fit in
/// what is left before the checksum (a fuzzed count of 2^60 must fail here, not in new[]).
inline void checkCountFits(const ByteReader& in, std::uint64_t count, std::size_t record_size,
                           const char* what) {
  const std::size_t available = in.remaining() > kCrcSize ? in.remaining() - kCrcSize : 0;
  if (count > available / record_size) {
    in.fail("truncated or corrupt: header says " + std::to_string(count) + " " + what + " (" +
            std::to_string(record_size) + " bytes each) but only " + std::to_string(available) +
            " bytes remain before the checksum");
  }
}

}  // namespace sparse_nav::io::map_file_detail
