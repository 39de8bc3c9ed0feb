#pragma once
// Whole-file reads and crash-safe whole-file writes. Every output file of sparse_nav goes through
// writeFileAtomically, so a reader (or a crash) never sees a half-written map, image or log.

#include <cstddef>
#include <string>
#include <vector>

namespace sparse_nav::io {

/// Writes `bytes` to `path` so that `path` holds either its old content or all of `bytes`, never a
/// mix: a uniquely named temporary file in the same directory (rename is only atomic within one
/// file system) is written, fsync'ed and renamed over `path`. The new file gets mode 0666 minus
/// the umask, like a plain fopen. On any failure the temporary file is removed and
/// core::InputError is thrown naming `path` and the system's reason (e.g. a missing directory).
void writeFileAtomically(const std::string& path, const std::string& bytes);

/// writeFileAtomically for a file produced piece by piece (a large map written as it is
/// encoded, so that the whole file is never held in memory): the constructor creates the
/// temporary file, write() appends (buffered), commit() makes `path` hold everything written.
/// Without commit() (an exception while producing the content), the destructor removes the
/// temporary file and `path` keeps its old content. Errors as writeFileAtomically's.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();
  void write(const char* data, std::size_t size);
  void write(const std::string& bytes) { write(bytes.data(), bytes.size()); }
  /// Flushes, fsyncs and renames over the path; the writer is done afterwards.
  void commit();

 private:
  void flush();
  void writeAll(const char* data, std::size_t size);
  std::string path_, temp_name_;
  int fd_ = -1;
  std::size_t room_ = 0;  ///< the full-disk test seam's bytes left (SIZE_MAX: off)
  bool committed_ = false;
  std::vector<char> buffer_;
};

/// Reads the whole file. Throws core::InputError naming `path` and the reason.
std::string readFileBytes(const std::string& path);

/// Test seam (issue 17's fault injection, for machines where a test cannot mount a small tmpfs):
/// while set, writeFileAtomically into `directory` (the path's own directory, compared as text)
/// fails as on a full disk: the temporary file is created, its first write past `bytes` fails
/// with ENOSPC, and the old file stays. "" turns it off. Process-wide. A nodelet manager gets
/// it from the environment variable SPARSE_NAV_TEST_FULL_DISK=DIRECTORY[:BYTES], read at the
/// first write (test/ros/fault_injection_io.test sets it); unset in normal use.
void setFullDiskForTesting(const std::string& directory, std::size_t bytes = 0);

}  // namespace sparse_nav::io
