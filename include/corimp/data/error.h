#pragma once
// The one exception type the libraries throw: its message names the input and what was expected,
// so a tool's main() can print it as a single line and exit non-zero.

#include <stdexcept>
#include <string>

namespace corimp {

/// \brief An error caused by bad input (file, shape, value, parameter), with a one-line message.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace corimp
