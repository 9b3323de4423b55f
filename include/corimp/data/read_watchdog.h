#pragma once
// A corrupted file can make a library call loop for good where no check of ours runs first: Debian's libhdf5
// 1.10 spins in H5HG_read when a variable-length string's global heap is damaged. A read of a user's file is
// therefore guarded: if it has not finished in time, one line says so and the process exits 1, instead of a
// tool (or a node at start, which roslaunch's required="true" cannot see) hanging for good. The time is the
// reading thread's CPU time: a read starved by a loaded machine (a large dataset read at nice 19 beside two
// builds took more than its 25 s of wall time) is slow, not stuck, and a loop that spins for good uses CPU.

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace corimp {

/// \brief Ends the process with one line on stderr and exit 1 if the thread that made it has used `cpuSeconds` of
/// CPU time within its scope (a library call spinning for good), or the scope has lasted `wallSeconds` (one
/// waiting for good).
class ReadWatchdog {
 public:
  ReadWatchdog(const std::string& path, double cpuSeconds, double wallSeconds);
  /// With the CPU time a read of `path` may take, readTimeoutSeconds(path), and ten times that of wall time.
  explicit ReadWatchdog(const std::string& path);
  ~ReadWatchdog();
  ReadWatchdog(const ReadWatchdog&) = delete;
  ReadWatchdog& operator=(const ReadWatchdog&) = delete;

  /// What happens when a read is stuck: by default the line goes to stderr and the process exits 1; the fuzz
  /// driver reports it as a rejection instead. `line` has no newline. The handler must not return.
  using StuckHandler = void (*)(const char* line);
  static void setStuckHandler(StuckHandler handler);

 private:
  std::mutex mutex_;
  std::condition_variable finished_;
  bool done_ = false;
  std::thread thread_;
};

/// How much CPU time reading `path` may take: the base time (20 s, or the environment's CORIMP_READ_TIMEOUT in
/// seconds) plus one second per 50 MB of the file (reading one takes a small fraction of that).
double readTimeoutSeconds(const std::string& path);

}  // namespace corimp
