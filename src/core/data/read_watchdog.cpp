#include "corimp/data/read_watchdog.h"

#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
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

namespace {

double cpuSecondsOf(clockid_t clock) {
  timespec now{};
  if (clock_gettime(clock, &now) != 0) return 0.0;
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

}  // namespace

ReadWatchdog::ReadWatchdog(const std::string& path, double cpuSeconds, double wallSeconds) {
  clockid_t reader{};  // the CPU clock of the thread that reads (this one)
  const bool haveClock = pthread_getcpuclockid(pthread_self(), &reader) == 0;
  const double cpuAtStart = haveClock ? cpuSecondsOf(reader) : 0.0;
  thread_ = std::thread([this, path, cpuSeconds, wallSeconds, reader, haveClock, cpuAtStart] {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto start = std::chrono::steady_clock::now();
    const auto poll = std::chrono::duration<double>(std::min(0.1, cpuSeconds / 4));
    for (;;) {
      if (finished_.wait_for(lock, poll, [this] { return done_; })) return;
      const double used = haveClock ? cpuSecondsOf(reader) - cpuAtStart : 0.0;
      const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      // without the thread's clock, wall time is all there is to go by
      const bool spinning = used >= cpuSeconds || (!haveClock && waited >= cpuSeconds);
      if (!spinning && waited < wallSeconds) continue;
      char when[48];
      std::snprintf(when, sizeof when, spinning ? "%.0f s of CPU time" : "%.0f s", spinning ? cpuSeconds : wallSeconds);
      const std::string line = path + ": reading it did not finish in " + when + " (" +
                               (spinning ? "stuck" : "waiting") + " inside the file library: the file is corrupted)";
      g_stuck_handler.load()(line.c_str());
    }
  });
}

ReadWatchdog::ReadWatchdog(const std::string& path)
    : ReadWatchdog(path, readTimeoutSeconds(path), 10 * readTimeoutSeconds(path)) {}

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
