#include "corimp/experiment/process.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>

#include "corimp/data/error.h"

namespace corimp::experiment {
namespace {

std::vector<char*> cArgs(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  return args;
}

/// In the child, after fork: what it needs before exec (only async-signal-safe calls but setenv, which is
/// safe here because the runner's threads never touch the environment).
[[noreturn]] void execChild(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env,
                            bool search_path) {
  for (const auto& [key, value] : env) setenv(key.c_str(), value.c_str(), 1);
  std::vector<char*> args = cArgs(argv);
  if (search_path)
    execvp(args[0], args.data());
  else
    execv(args[0], args.data());
  const std::string message = argv[0] + ": cannot start: " + std::strerror(errno) + "\n";
  if (write(STDERR_FILENO, message.data(), message.size()) < 0) _exit(127);
  _exit(127);
}

/// In the child, after fork (plain system calls only): SpawnOptions::background. The session of its own lets
/// its autogroup be lowered without lowering the launching terminal's. Best effort: without autogroup scheduling
/// the file is absent; the child runs either way.
void moveToBackground() {
  setsid();
  setpriority(PRIO_PROCESS, 0, 19);
  const int autogroup = open("/proc/self/autogroup", O_WRONLY | O_CLOEXEC);
  if (autogroup < 0) return;
  if (write(autogroup, "19", 2) < 0) {
    // refused: the process nice still applies within the session
  }
  close(autogroup);
}

}  // namespace

pid_t spawnProcess(const std::vector<std::string>& argv, const SpawnOptions& options) {
  if (argv.empty()) throw Error("spawnProcess: no command");
  int log = -1;
  if (!options.log_path.empty()) {
    log = open(options.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log < 0) throw Error(options.log_path + ": cannot open the log: " + std::strerror(errno));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(argv[0] + ": cannot fork: " + std::strerror(errno));
  if (pid == 0) {
    if (options.die_with_parent) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);  // the parent died before prctl took effect
    }
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    if (options.background) moveToBackground();
    if (log >= 0) {
      dup2(log, STDOUT_FILENO);
      dup2(log, STDERR_FILENO);
    }
    execChild(argv, options.env, /*search_path=*/false);
  }
  if (log >= 0) close(log);
  return pid;
}

int exitCodeOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 1;
}

int waitProcess(pid_t pid, double* cpu_seconds) {
  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) throw Error("waitpid: " + std::string(std::strerror(errno)));
  }
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  if (cpu_seconds != nullptr) *cpu_seconds = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  return exitCodeOf(status);
}

CommandOutput runCommand(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env) {
  if (argv.empty()) throw Error("runCommand: no command");
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw Error("pipe: " + std::string(std::strerror(errno)));
  const pid_t pid = fork();
  if (pid < 0) throw Error(argv[0] + ": cannot fork: " + std::strerror(errno));
  if (pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    dup2(pipe_fds[1], STDERR_FILENO);
    execChild(argv, env, /*search_path=*/argv[0].find('/') == std::string::npos);
  }
  close(pipe_fds[1]);
  CommandOutput result;
  char buffer[4096];
  for (;;) {
    const ssize_t got = read(pipe_fds[0], buffer, sizeof buffer);
    if (got > 0) {
      result.output.append(buffer, static_cast<std::size_t>(got));
    } else if (got == 0 || errno != EINTR) {
      break;
    }
  }
  close(pipe_fds[0]);
  result.exit_code = waitProcess(pid);
  if (result.exit_code == 127 && result.output.find("cannot start") != std::string::npos)
    throw Error(argv[0] + ": cannot start it (not installed or not on PATH?)");
  return result;
}

std::string selfExecutable() {
  char path[4096];
  const ssize_t length = readlink("/proc/self/exe", path, sizeof path - 1);
  if (length <= 0) throw Error("cannot read /proc/self/exe");
  return std::string(path, static_cast<std::size_t>(length));
}

}  // namespace corimp::experiment
