#pragma once
// The parsers a user's files reach, each as a function of the file's bytes: what the fuzz driver
// (fuzz_parsers.cpp) feeds mutated real files to. A target returns when the input was accepted (after
// checking that what it produced is sound), throws corimp::Error when it was rejected with a clear
// message, and throws FuzzFailure when it saw something that must never happen (a NaN in an output,
// a file left behind). Anything else — another exception, a crash, a hang — the driver counts as a
// failure too.

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace corimp::fuzz {

/// \brief An outcome no input may cause, with what was seen.
struct FuzzFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// \brief One parser under test.
struct FuzzTarget {
  std::string name;       ///< "dataset", "model", ...
  std::string extension;  ///< of the file the bytes are written to: ".h5", ".bag", ".yaml"
  /// Parses `input` (a file holding the bytes) and uses what it got; may write files into `scratch`
  /// (an empty folder), which must then be complete and valid, or absent.
  std::function<void(const std::string& input, const std::string& scratch)> run;
};

/// Every target, in a fixed order.
const std::vector<FuzzTarget>& fuzzTargets();

/// The target called `name`; throws corimp::Error listing the names if there is none.
const FuzzTarget& fuzzTarget(const std::string& name);

}  // namespace corimp::fuzz
