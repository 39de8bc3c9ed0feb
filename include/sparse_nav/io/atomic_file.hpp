#pragma once
// Whole-file reads and crash-safe whole-file writes. Every output file of sparse_nav goes through
// writeFileAtomically, so a reader (or a crash) never sees a half-written map, image or log.

#include <cstddef>
#include <string>

namespace sparse_nav::io {

/// Writes `bytes` to `path` so that `path` holds either its old content or all of `bytes`, never a
/// mix: a uniquely named temporary file in the same directory (rename is only atomic within one
/// file system) is written, fsync'ed and renamed over `path`. The new file gets mode 0666 minus
/// the umask, like a plain fopen. On any failure the temporary file is removed and
/// core::InputError is thrown naming `path` and the system's reason (e.g. a missing directory).
void writeFileAtomically(const std::string& path, const std::string& bytes);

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
