#include "sparse_nav/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <random>
#include <stdexcept>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::io {
namespace {

using core::InputError;

std::string reason(int err) { return std::strerror(err); }

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

/// A name no other writer (thread, process, crashed earlier run) uses: pid + per-process counter +
/// random bits. O_EXCL below still guards against the unlikely collision.
std::string temporaryNameFor(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  thread_local std::mt19937_64 rng{std::random_device{}()};
  char suffix[64];
  std::snprintf(suffix, sizeof(suffix), ".tmp.%ld.%lu.%08llx", static_cast<long>(::getpid()),
                counter.fetch_add(1), static_cast<unsigned long long>(rng() & 0xffffffffULL));
  return path + suffix;
}

/// setFullDiskForTesting's state; the environment is read once, at the first write.
struct FullDisk {
  std::mutex mutex;
  bool initialised = false;
  std::string directory;  ///< "" = off
  std::size_t bytes = 0;
};
FullDisk& fullDisk() {
  static FullDisk state;
  return state;
}

/// How many bytes a write into `directory` may still put into a file before ENOSPC (the seam),
/// or SIZE_MAX when the seam is off for it.
std::size_t fullDiskLimit(const std::string& directory) {
  FullDisk& f = fullDisk();
  std::lock_guard<std::mutex> lock(f.mutex);
  if (!f.initialised) {
    f.initialised = true;
    if (const char* env = std::getenv("SPARSE_NAV_TEST_FULL_DISK"); env && *env) {
      const std::string value(env);
      const auto colon = value.rfind(':');
      f.directory = value.substr(0, colon);
      if (colon != std::string::npos)
        f.bytes = static_cast<std::size_t>(std::strtoull(value.c_str() + colon + 1, nullptr, 10));
    }
  }
  if (f.directory.empty() || f.directory != directory) return SIZE_MAX;
  return f.bytes;
}

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
  throw InputError("cannot write '" + path + "': " + what + ": " + reason(err));
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  AtomicFileWriter writer(path);
  writer.write(bytes);
  writer.commit();
}

namespace {
constexpr std::size_t kWriteBuffer = std::size_t{1} << 20;
}  // namespace

AtomicFileWriter::AtomicFileWriter(const std::string& path) : path_(path) {
  if (path.empty()) throw InputError("cannot write a file with an empty path");
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    temp_name_ = temporaryNameFor(path);
    fd_ = ::open(temp_name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST) fail("cannot create temporary file", path, errno);
  }
  if (fd_ < 0) fail("cannot create a unique temporary file", path, EEXIST);
  room_ = fullDiskLimit(directoryOf(path));  // SIZE_MAX unless a test fills the disk
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(temp_name_.c_str());
}

void AtomicFileWriter::write(const char* data, std::size_t size) {
  if (committed_) throw std::logic_error("AtomicFileWriter::write after commit");
  if (buffer_.empty() && size >= kWriteBuffer) {  // a whole file at once: no copy
    writeAll(data, size);
    return;
  }
  while (size > 0) {
    const std::size_t n = std::min(size, kWriteBuffer - buffer_.size());
    buffer_.insert(buffer_.end(), data, data + n);
    data += n;
    size -= n;
    if (buffer_.size() == kWriteBuffer) flush();
  }
}

void AtomicFileWriter::flush() {
  writeAll(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void AtomicFileWriter::writeAll(const char* data, std::size_t left) {
  while (left > 0) {
    if (room_ == 0) {
      errno = ENOSPC;
      fail("write failed", path_, errno);
    }
    const ssize_t n = ::write(fd_, data, std::min(left, room_));
    if (n > 0 && room_ != SIZE_MAX) room_ -= static_cast<std::size_t>(n);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", path_, errno);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

void AtomicFileWriter::commit() {
  if (committed_) throw std::logic_error("AtomicFileWriter::commit twice");
  flush();
  // Data must be on disk before the rename makes it visible, or a crash could leave an empty
  // file under the final name (the classic ext4 delayed-allocation surprise).
  if (::fsync(fd_) != 0) fail("fsync failed", path_, errno);
  const int rc = ::close(fd_);  // close errors too (on NFS they can be the first write error)
  fd_ = -1;
  if (rc != 0) fail("close failed", path_, errno);
  if (::rename(temp_name_.c_str(), path_.c_str()) != 0) fail("rename failed", path_, errno);
  committed_ = true;

  // Persist the directory entry too. Best effort: some file systems refuse fsync on directories,
  // and the file's content is already safe.
  const int dir_fd = ::open(directoryOf(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

void setFullDiskForTesting(const std::string& directory, std::size_t bytes) {
  FullDisk& f = fullDisk();
  std::lock_guard<std::mutex> lock(f.mutex);
  f.initialised = true;  // an explicit setting wins over the environment
  f.directory = directory;
  f.bytes = bytes;
}

std::string readFileBytes(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError("cannot open '" + path + "': " + reason(errno));
  // Closes on every exit, including std::bad_alloc from append.
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  std::string bytes;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    bytes.reserve(static_cast<std::size_t>(st.st_size));
  }
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError("cannot read '" + path + "': " + reason(errno));
    }
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  return bytes;
}

}  // namespace sparse_nav::io
