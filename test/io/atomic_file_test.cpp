#include "sparse_nav/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <thread>
#include <vector>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::io {
namespace {

namespace fs = std::filesystem;
using core::InputError;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char t[] = "/tmp/sparse_nav_atomic_test_XXXXXX";
    dir_ = mkdtemp(t);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string errorOf(const std::string& path, const std::string& bytes) const {
    try {
      writeFileAtomically(path, bytes);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  std::string dir_;
};

TEST_F(AtomicFileTest, WritesAndOverwrites) {
  const std::string path = dir_ + "/f.bin";
  const std::string binary("a\0b\xff\n", 5);
  writeFileAtomically(path, binary);
  EXPECT_EQ(readFileBytes(path), binary);
  writeFileAtomically(path, "second");
  EXPECT_EQ(readFileBytes(path), "second");
  writeFileAtomically(path, "");
  EXPECT_EQ(readFileBytes(path), "");
  const std::string big(3 << 20, 'x');  // several read() and write() chunks
  writeFileAtomically(path, big);
  EXPECT_EQ(readFileBytes(path), big);
  EXPECT_EQ(entries(), std::vector<std::string>{"f.bin"});
}

TEST_F(AtomicFileTest, RelativePathsWork) {
  const fs::path old = fs::current_path();
  fs::current_path(dir_);
  writeFileAtomically("rel.txt", "r");
  fs::current_path(old);
  EXPECT_EQ(readFileBytes(dir_ + "/rel.txt"), "r");
}

TEST_F(AtomicFileTest, NewFilesGetUmaskPermissions) {
  const mode_t old = ::umask(022);
  writeFileAtomically(dir_ + "/p", "x");
  ::umask(old);
  struct stat st {};
  ASSERT_EQ(::stat((dir_ + "/p").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644U);
}

TEST_F(AtomicFileTest, MissingDirectoryThrowsAndLeavesNothing) {
  const std::string msg = errorOf(dir_ + "/missing/f.txt", "data");
  EXPECT_NE(msg.find(dir_ + "/missing/f.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  EXPECT_TRUE(entries().empty());
}

TEST_F(AtomicFileTest, FailedRenameRemovesTheTemporaryFile) {
  // The target is a directory: the temporary is written, the rename fails (EISDIR).
  fs::create_directory(dir_ + "/target");
  const std::string msg = errorOf(dir_ + "/target", "data");
  EXPECT_NE(msg.find("rename failed"), std::string::npos) << msg;
  EXPECT_EQ(entries(), std::vector<std::string>{"target"});
}

// The full-disk seam (fault injection where no tmpfs can be mounted): the write fails with
// ENOSPC after the allowed bytes, the old file stays whole, no temporary is left; other
// directories and, once off, this one write normally.
TEST_F(AtomicFileTest, FullDiskSeamFailsTheWriteAndKeepsTheOldFile) {
  const std::string path = dir_ + "/map.map";
  writeFileAtomically(path, "old content");
  setFullDiskForTesting(dir_, 4);
  const std::string msg = errorOf(path, std::string(100, 'n'));
  EXPECT_NE(msg.find("No space left on device"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_EQ(readFileBytes(path), "old content");
  EXPECT_EQ(entries(), std::vector<std::string>{"map.map"});
  EXPECT_EQ(errorOf(path, "abc"), "");  // fits in the 4 bytes left
  EXPECT_EQ(readFileBytes(path), "abc");
  setFullDiskForTesting("");
  writeFileAtomically(path, std::string(100, 'n'));
  EXPECT_EQ(readFileBytes(path).size(), 100u);
}

TEST_F(AtomicFileTest, EmptyPathThrows) { EXPECT_NE(errorOf("", "x"), ""); }

TEST_F(AtomicFileTest, ConcurrentWritersNeverMixContents) {
  const std::string path = dir_ + "/shared";
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20; ++i) writeFileAtomically(path, std::string(10000, 'a' + t));
    });
  }
  for (auto& th : threads) th.join();
  const std::string content = readFileBytes(path);
  ASSERT_EQ(content.size(), 10000U);
  EXPECT_EQ(content, std::string(10000, content[0]));
  EXPECT_EQ(entries(), std::vector<std::string>{"shared"});
}

TEST_F(AtomicFileTest, ReadErrorsNameThePath) {
  try {
    readFileBytes(dir_ + "/none");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir_ + "/none"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos);
  }
  try {
    readFileBytes(dir_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Is a directory"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sparse_nav::io
