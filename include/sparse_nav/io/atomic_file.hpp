#pragma once
// Whole-file reads and crash-safe whole-file writes. Every output file of sparse_nav goes through
// writeFileAtomically, so a reader (or a crash) never sees a half-written map, image or log.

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

}  // namespace sparse_nav::io
