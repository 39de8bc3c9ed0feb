#include "sparse_nav/ros/atomic_bag.hpp"

#include <rosbag/exceptions.h>
#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::ros_io {

void writeBagAtomically(const std::string& path, const std::function<void(rosbag::Bag&)>& write) {
  namespace fs = std::filesystem;
  const fs::path out(path);
  const fs::path partial =
      out.parent_path() / (out.filename().string() + ".partial-" + std::to_string(getpid()));
  try {
    rosbag::Bag bag;
    try {
      bag.open(partial.string(), rosbag::bagmode::Write);
    } catch (const rosbag::BagException& e) {
      throw core::InputError(path + ": cannot write: " + e.what());
    }
    write(bag);
    bag.close();
    fs::rename(partial, out);
  } catch (...) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw;
  }
}

}  // namespace sparse_nav::ros_io
