#pragma once
// What every command-line tool shares: one-line errors and a non-zero exit, the stop flag, progress
// lines on stderr, JSON output files.

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/json_file.h"
#include "corimp/nn/kernel.h"

namespace corimp::tools {

/// "corimp 0.1.0, kernel avx512 (...)": what --version prints.
inline std::string versionLine() { return std::string("corimp ") + CORIMP_VERSION + ", " + nn::kernelSummary(); }

/// Chooses the CPU kernel (a bad CORIMP_KERNEL is the tool's error), adds --version, parses flags with
/// `app`, then runs `body`; any exception becomes "<tool>: error: <message>" and exit 1.
inline int runTool(CLI::App& app, int argc, char** argv, const std::function<void()>& body) {
  try {
    app.set_version_flag("--version", versionLine());
  } catch (const std::exception& e) {
    std::cerr << app.get_name() << ": error: " << e.what() << std::endl;
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    body();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << app.get_name() << ": error: " << e.what() << std::endl;
    return 1;
  }
}

/// Set by SIGINT and SIGTERM once installStopHandlers() ran: long tools poll it and stop at a safe point
/// (a training writes its checkpoint, a converter leaves no output, the runner stops its steps).
inline std::atomic<bool>& stopFlag() {
  static std::atomic<bool> flag{false};  // lock-free, so a signal handler may set it
  return flag;
}

inline void setStopFlag(int) { stopFlag() = true; }

inline void installStopHandlers() {
  stopFlag();  // constructed before any signal can arrive
  std::signal(SIGINT, setStopFlag);
  std::signal(SIGTERM, setStopFlag);
}

/// \brief Paces a tool's progress lines on stderr: the first line at once, then one every `period` seconds.
class ProgressPace {
 public:
  explicit ProgressPace(double period) : period_(period) {}
  /// Whether a line is due now (always when `force`); if so, the next one is due a period later.
  bool due(bool force = false) {
    const double now = elapsed();
    if (!force && printed_ && now - last_ < period_) return false;
    printed_ = true;
    last_ = now;
    return true;
  }
  /// seconds since construction
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  double period_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = 0.0;
  bool printed_ = false;
};

/// The --missing-as flag every tool that reads datasets takes.
inline void addMissingAsFlag(CLI::App& app, std::string& value) {
  app.add_option("--missing-as", value,
                 "how a file without 'action_mask' marks missing actions: none (all observed), nan or zero")
      ->check(CLI::IsMember(corimp::missingAsNames()))
      ->default_val("none");
}

}  // namespace corimp::tools
