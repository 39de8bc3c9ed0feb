#pragma once
// Errors about user input (files, parameters). Library code throws these; tools and nodelets
// catch them and report. Nothing in the library calls exit().

#include <stdexcept>
#include <string>

namespace sparse_nav::core {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace sparse_nav::core
