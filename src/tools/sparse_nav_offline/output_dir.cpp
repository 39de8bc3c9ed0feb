#include "output_dir.hpp"

#include <filesystem>
#include <system_error>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::offline {

void makeOutputDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw core::InputError(dir + ": cannot create output directory: " + ec.message());
  if (!std::filesystem::is_directory(dir, ec)) throw core::InputError(dir + ": not a directory");
}

}  // namespace sparse_nav::offline
