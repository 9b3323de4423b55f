#pragma once
// Output files appear complete or not at all: writers fill "<path>.tmp-<pid>" and rename at the end
// (a temporary file a killed writer left is removed by the next writer of the same path).

#include <string>

namespace corimp {

/// \brief A temporary sibling of `target` that becomes `target` on commit() and is removed otherwise.
class AtomicFile {
 public:
  /// Throws Error if `target` names a directory or its directory does not exist.
  explicit AtomicFile(std::string target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// where to write
  const std::string& tempPath() const { return temp_; }
  /// rename the temporary file onto the target
  void commit();

 private:
  std::string target_;
  std::string temp_;
  bool committed_ = false;
};

/// Writes `text` to `path` through an AtomicFile: the file appears complete or not at all. Error naming
/// `path` if it cannot be written.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace corimp
