#pragma once
// Child processes for the experiment runner: launching tools with their output in a log file, and
// capturing a short command's output (--version, git, sbatch, squeue). POSIX only, no shell involved.

#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

namespace corimp::experiment {

struct SpawnOptions {
  std::map<std::string, std::string> env;  ///< set in the child's environment
  std::string log_path;                    ///< stdout and stderr appended here; empty = inherited
  bool die_with_parent = false;            ///< the child gets SIGTERM if the launching process dies
  /// true: the child runs at nice 19 in a session of its own whose autogroup is at nice 19 too. Under autogroup
  /// scheduling (sched(7)) a nice counts only within its session, and roslaunch starts every node in a session
  /// of its own, so nice alone leaves the child an equal of every node (bench/background_load.py measures it;
  /// SCHED_IDLE on top made the nodes' wake-ups later there, so it is not used).
  bool background = false;
};

/// Starts argv[0] (a path) with `argv`; Error if it cannot be started.
pid_t spawnProcess(const std::vector<std::string>& argv, const SpawnOptions& options = {});

/// The exit status as a shell reports it: the exit code, or 128 + the signal that ended it.
int exitCodeOf(int wait_status);

/// Waits for `pid` (retrying on EINTR) and returns exitCodeOf its status. `cpu_seconds`, if given, gets
/// the user + system time of the process and its waited-for children: what a step costs on a busy machine.
int waitProcess(pid_t pid, double* cpu_seconds = nullptr);

struct CommandOutput {
  int exit_code = 0;
  std::string output;  ///< stdout and stderr together
};

/// Runs argv[0] (looked up on PATH if it has no '/') and returns its output; Error if it cannot start.
CommandOutput runCommand(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env = {});

/// This executable's absolute path (/proc/self/exe).
std::string selfExecutable();

}  // namespace corimp::experiment
