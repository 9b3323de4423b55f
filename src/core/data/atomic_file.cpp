#include "corimp/data/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "corimp/data/error.h"

namespace corimp {

namespace fs = std::filesystem;

namespace {

// A writer killed before its rename (kill -9, the OOM killer) leaves its temporary file behind: those of
// `target` whose process no longer runs are removed, so repeated kills do not fill the disk.
void removeStaleTemps(const fs::path& dir, const std::string& target) {
  const std::string prefix = target + ".tmp-";
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
    const pid_t owner = static_cast<pid_t>(std::stol(pid));
    if (owner != ::getpid() && ::kill(owner, 0) != 0 && errno == ESRCH) fs::remove(entry.path(), ec);
  }
}

}  // namespace

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
  const fs::path path(target_);
  if (fs::is_directory(path)) throw Error(target_ + ": is a directory, expected an output file path");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw Error(target_ + ": directory " + dir.string() + " does not exist");
  removeStaleTemps(dir, path.filename().string());
  temp_ = target_ + ".tmp-" + std::to_string(::getpid());
}

AtomicFile::~AtomicFile() {
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicFile::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw Error(target_ + ": cannot rename " + temp_ + " onto it: " + ec.message());
  committed_ = true;
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile output(path);
  {
    std::ofstream stream(output.tempPath());
    stream << text;
    stream.close();  // a full disk shows only here, when the buffer is written: never rename a short file
    if (!stream) throw Error(path + ": cannot write (disk full?)");
  }
  output.commit();
}

}  // namespace corimp
