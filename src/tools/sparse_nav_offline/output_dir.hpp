#pragma once
// The --out DIR of the subcommands.

#include <string>

namespace sparse_nav::offline {

/// mkdir -p; throws core::InputError with a clear message when DIR is a file or not writable.
void makeOutputDirectory(const std::string& dir);

}  // namespace sparse_nav::offline
