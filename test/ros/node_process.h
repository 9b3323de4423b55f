#pragma once
// Node binaries run as child processes whose output and exit code a test inspects.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace corimp::test {

/// \brief A node binary started as a child process, stdout and stderr going to a log file.
class NodeProcess {
 public:
  /// Starts `binary` as node `name` (private params /<name>/...) on the test's master.
  NodeProcess(const std::string& binary, const std::string& name, const std::string& log) : log_(log) {
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
    const std::string nameArg = "__name:=" + name;
    std::vector<char*> argv = {const_cast<char*>(binary.c_str()), const_cast<char*>(nameArg.c_str()), nullptr};
    if (posix_spawn(&pid_, binary.c_str(), &files, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&files);
  }
  ~NodeProcess() {
    if (pid_ > 0 && exitCode_ == kRunning) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  NodeProcess(const NodeProcess&) = delete;
  NodeProcess& operator=(const NodeProcess&) = delete;

  bool started() const { return pid_ > 0; }
  void signal(int number) const { kill(pid_, number); }

  /// The exit code once the process ends within `seconds`; kTimedOut (after killing it) otherwise,
  /// kSignalled if a signal ended it.
  int wait(double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (exitCode_ == kRunning) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exitCode_ = WIFEXITED(status) ? WEXITSTATUS(status) : kSignalled;
      } else if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        exitCode_ = kTimedOut;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    return exitCode_;
  }

  std::string output() const {
    std::ifstream in(log_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  std::vector<std::string> fatalLines() const {
    std::vector<std::string> lines;
    std::stringstream text(output());
    for (std::string line; std::getline(text, line);)
      if (line.find("FATAL") != std::string::npos) lines.push_back(line);
    return lines;
  }

  static constexpr int kRunning = -1000, kTimedOut = -1001, kSignalled = -1002;

 private:
  std::string log_;
  pid_t pid_ = -1;
  int exitCode_ = kRunning;
};

}  // namespace corimp::test
