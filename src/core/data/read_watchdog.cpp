#include "corimp/data/read_watchdog.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace corimp {

namespace {

[[noreturn]] void printAndExit(const char* line) {
  // write(2) and _exit: the stuck thread holds the library's locks, so neither stdio's nor atexit's may run.
  const std::string text = std::string(line) + "\n";
  if (write(STDERR_FILENO, text.data(), text.size()) < 0) _exit(1);
  _exit(1);
}

std::atomic<ReadWatchdog::StuckHandler> g_stuck_handler{printAndExit};

}  // namespace

ReadWatchdog::ReadWatchdog(const std::string& path, double seconds) {
  thread_ = std::thread([this, path, seconds] {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto limit = std::chrono::duration<double>(seconds);
    if (finished_.wait_for(lock, limit, [this] { return done_; })) return;
    char when[32];
    std::snprintf(when, sizeof when, "%.0f s", seconds);
    const std::string line =
        path + ": reading it did not finish in " + when + " (stuck inside the file library: the file is corrupted)";
    g_stuck_handler.load()(line.c_str());
  });
}

ReadWatchdog::ReadWatchdog(const std::string& path) : ReadWatchdog(path, readTimeoutSeconds(path)) {}

ReadWatchdog::~ReadWatchdog() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  finished_.notify_one();
  thread_.join();
}

void ReadWatchdog::setStuckHandler(StuckHandler handler) { g_stuck_handler = handler ? handler : printAndExit; }

double readTimeoutSeconds(const std::string& path) {
  double base = 20.0;
  if (const char* text = std::getenv("CORIMP_READ_TIMEOUT")) {
    char* end = nullptr;
    const double value = std::strtod(text, &end);
    if (end != text && *end == '\0' && value > 0) base = value;
  }
  std::error_code error;
  const auto bytes = std::filesystem::file_size(path, error);
  return base + (error ? 0.0 : static_cast<double>(bytes) / 50e6);
}

}  // namespace corimp
