#include "corimp/experiment/local_backend.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <map>
#include <set>
#include <thread>

#include "corimp/data/error.h"
#include "corimp/experiment/process.h"

namespace corimp::experiment {

LocalBackend::LocalBackend(std::string runner, int jobs, int threads_per_job, bool background)
    : runner_(std::move(runner)),
      jobs_(std::max(1, jobs)),
      threadsPerJob_(std::max(1, threads_per_job)),
      background_(background) {}

void LocalBackend::run(const Plan& plan, const std::vector<std::string>& pending, RunMonitor& monitor) {
  // failed: failed, or will never run because a dependency failed
  auto [waiting, done, failed] = startingSets(plan, pending);
  std::map<pid_t, const Step*> running;
  SpawnOptions options;
  options.env = {{"OMP_NUM_THREADS", std::to_string(threadsPerJob_)},
                 {"OPENBLAS_NUM_THREADS", std::to_string(threadsPerJob_)}};
  options.die_with_parent = true;  // a killed runner takes its steps with it (they keep their checkpoints)
  // Steps in a session of their own miss the terminal's Ctrl-C; the SIGTERM of a stop below still reaches them.
  options.background = background_;
  bool stopping = false;
  auto last_tick = std::chrono::steady_clock::now();

  for (;;) {
    if (!stopping && monitor.stopRequested()) {
      stopping = true;
      for (const auto& [pid, step] : running) kill(pid, SIGTERM);
    }
    if (!stopping) {
      const std::vector<const Step*> ready = readySteps(plan, waiting, done, failed);
      for (const Step* step : ready) {
        if (static_cast<int>(running.size()) >= jobs_) break;
        running[spawnProcess(stepCommand(runner_, plan, step->id), options)] = step;
        waiting.erase(step->id);
        monitor.stepStarted(*step);
      }
    }
    // Nothing runs: all done, stopping, or what is left waits on steps that will never be done.
    if (running.empty()) return;

    int wait_status = 0;
    const pid_t pid = waitpid(-1, &wait_status, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const Step* step = running[pid];
      running.erase(pid);
      StepStatus status = readStepStatus(plan, *step);
      if (status.state == StepState::Pending && !stopping) {
        // The step process ended without a status: it could not run the tool, or was killed from outside.
        status.state = StepState::Failed;
        status.exit_code = exitCodeOf(wait_status);
        status.error = "the step process ended with code " + std::to_string(status.exit_code) +
                       " and no status (its error is on the runner's stderr)";
      }
      (status.state == StepState::Done ? done : failed).insert(step->id);
      monitor.stepFinished(*step, status);
      continue;
    }
    if (pid < 0 && errno != EINTR && errno != ECHILD) throw Error("waitpid: cannot wait for the steps");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (std::chrono::steady_clock::now() - last_tick >= std::chrono::seconds(1)) {
      last_tick = std::chrono::steady_clock::now();
      monitor.tick();
    }
  }
}

}  // namespace corimp::experiment
