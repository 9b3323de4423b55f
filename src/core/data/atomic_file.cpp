#include "corimp/data/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "corimp/data/error.h"

namespace corimp {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
  const fs::path path(target_);
  if (fs::is_directory(path)) throw Error(target_ + ": is a directory, expected an output file path");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw Error(target_ + ": directory " + dir.string() + " does not exist");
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
    if (!stream) throw Error(path + ": cannot write");
  }
  output.commit();
}

}  // namespace corimp
