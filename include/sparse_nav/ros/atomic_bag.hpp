#pragma once
// A rosbag written atomically (the bag tools' output): into PATH.partial-PID, renamed onto PATH
// only when complete, so a failed or interrupted conversion never leaves a half bag at PATH.

#include <rosbag/bag.h>

#include <functional>
#include <string>

namespace sparse_nav::ros_io {

/// Opens the partial file, calls write(bag), closes and renames it to `path`. A file that cannot
/// be opened is a core::InputError naming `path`; on any exception the partial file is removed
/// and the exception passed on.
void writeBagAtomically(const std::string& path, const std::function<void(rosbag::Bag&)>& write);

}  // namespace sparse_nav::ros_io
