#include "corimp/experiment/slurm_backend.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/experiment/process.h"

// How Slurm behaves here is in test/SLURM_NOTES.md (every fact checked on a real single-node cluster):
// `sbatch --parsable` prints the array's job id; `squeue -h -r -j IDS` lists each task still queued (pending
// or running) on a line of its own and nothing once all have left; squeue exits 1 with "Invalid job id" when
// it knows none of IDS; a task whose output folder is missing fails before it runs; a request larger than
// the partition pends forever with reason PartitionConfig.

namespace corimp::experiment {
namespace {

using Clock = std::chrono::steady_clock;

/// Tasks per sbatch call: Slurm's default MaxArraySize is 1001 (indices 0-1000).
constexpr std::size_t kMaxArrayTasks = 1000;
/// How long a stop waits for the SIGINTed steps (a training writes its checkpoint) before a plain scancel.
constexpr double kStopGraceSeconds = 120.0;
/// How long squeue may keep failing (controller down or restarting) before the run gives up.
constexpr double kQueueOutageSeconds = 600.0;

/// Pending reasons that never clear by themselves: the request does not fit the partition or the account
/// (PartitionConfig, for more CPUs than a node has, is the one checked in test/SLURM_NOTES.md).
const std::set<std::string>& hopelessReasons() {
  static const std::set<std::string> reasons = {"PartitionConfig",    "BadConstraints", "PartitionTimeLimit",
                                                "PartitionNodeLimit", "InvalidAccount", "InvalidQOS"};
  return reasons;
}

std::string shellQuoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string trimmed(const std::string& text) {
  const std::size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t\r\n") - begin + 1);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);)
    if (!trimmed(line).empty()) out.push_back(trimmed(line));
  return out;
}

/// The command's output as one line for a message.
std::string oneLine(const std::string& text) {
  std::string line = joined(lines(text), " | ");
  if (line.size() > 400) line = line.substr(0, 400) + "...";
  return line.empty() ? "(no output)" : line;
}

bool allDigits(const std::string& text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// The indices of squeue's %K: "3", or on a folded line "2-5%2" or "0,2-4".
std::vector<int> taskIndices(std::string text) {
  text = text.substr(0, text.find('%'));
  std::vector<int> indices;
  std::istringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    const std::size_t dash = item.find('-');
    const std::string first = item.substr(0, dash), last = dash == std::string::npos ? first : item.substr(dash + 1);
    if (!allDigits(first) || !allDigits(last)) continue;
    for (int i = std::stoi(first); i <= std::stoi(last); ++i) indices.push_back(i);
  }
  return indices;
}

/// The last non-empty line of a file, "" if none.
std::string lastLine(const std::string& path) {
  std::ifstream file(path);
  std::string line, last;
  while (std::getline(file, line))
    if (!trimmed(line).empty()) last = trimmed(line);
  if (last.size() > 300) last = last.substr(0, 300) + "...";
  return last;
}

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// One step as one array task.
struct Task {
  const Step* step = nullptr;
  std::string array;   ///< the array's job id
  int index = 0;       ///< SLURM_ARRAY_TASK_ID
  std::string output;  ///< its --output file
  bool seen_running = false;
  int polls_gone = 0;  ///< polls since it left the queue without a status the filesystem shows
};

/// What one squeue poll saw of a queued task.
struct Queued {
  std::string state;   ///< PD, R, CG, ...
  std::string reason;  ///< why it pends
};

class SlurmRun {
 public:
  SlurmRun(const std::string& runner, const SlurmSettings& settings, int threads, const Plan& plan, RunMonitor& monitor)
      : runner_(runner),
        settings_(settings),
        threads_(threads),
        plan_(plan),
        monitor_(monitor),
        slurmDir_(plan.out_dir + "/slurm") {}

  void run(const std::vector<std::string>& pending) {
    StepSets sets = startingSets(plan_, pending);
    waiting_ = std::move(sets.waiting);
    done_ = std::move(sets.done);
    failed_ = std::move(sets.failed);
    auto last_poll = Clock::now(), last_tick = Clock::now();
    if (!monitor_.stopRequested()) submitReady();
    for (;;) {
      if (!stopping_ && monitor_.stopRequested()) beginStop();
      if (stopping_ && !killed_ && !tasks_.empty() && secondsSince(stopStarted_) > kStopGraceSeconds) {
        scancel({});  // SIGTERM now, SIGKILL after the cluster's KillWait
        killed_ = true;
      }
      if (tasks_.empty()) return;  // nothing runs, and nothing more can start (or we are stopping)

      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (secondsSince(last_tick) >= 1.0) {
        last_tick = Clock::now();
        monitor_.tick();
      }
      const double poll = stopping_ ? std::min(settings_.poll_seconds, 2.0) : settings_.poll_seconds;
      if (secondsSince(last_poll) >= poll) {
        last_poll = Clock::now();
        pollQueue();
        if (!stopping_) submitReady();  // what the finished tasks made ready, and retries
        // A SIGINT that reached a task while its batch step was still starting is lost (the task then runs to its
        // end): sent again at each poll until the tasks end. A tool stops at the first it sees; the others find it
        // stopping already.
        if (stopping_ && !killed_ && !tasks_.empty()) scancel({"--signal=INT", "--batch"});
      }
    }
  }

 private:
  // ---- submitting ----
  void submitReady() {
    std::vector<const Step*> ready = readySteps(plan_, waiting_, done_, failed_);
    if (settings_.max_parallel > 0) {  // at most max_parallel tasks queued at once, over all our arrays
      const std::size_t room =
          static_cast<std::size_t>(std::max(0, settings_.max_parallel - static_cast<int>(tasks_.size())));
      if (ready.size() > room) ready.resize(room);
    }
    for (std::size_t first = 0; first < ready.size(); first += kMaxArrayTasks) {
      const std::vector<const Step*> batch(ready.begin() + first,
                                           ready.begin() + std::min(ready.size(), first + kMaxArrayTasks));
      submit(batch);
    }
  }

  /// One `sbatch --array` job: task i runs `runner --out DIR --run-step <the i-th id of its list>`.
  void submit(const std::vector<const Step*>& steps) {
    std::filesystem::create_directories(slurmDir_);  // the --output folder must exist before sbatch
    std::string name;
    for (int n = 0;; ++n) {  // a fresh name, also across invocations of the same run
      name = "array-" + std::to_string(n);
      if (!std::filesystem::exists(slurmDir_ + "/" + name + ".steps")) break;
    }
    const std::string base = slurmDir_ + "/" + name;
    {
      std::ofstream list(base + ".steps");
      for (const Step* step : steps) list << step->id << "\n";
      if (!list) throw Error(base + ".steps: cannot write");
    }
    {
      std::ofstream script(base + ".sh");
      script << "#!/bin/bash\n"
             << "# run_experiment --backend slurm: array task i runs step i of " << name << ".steps\n"
             << "mapfile -t steps < " << shellQuoted(base + ".steps") << "\n"
             << "step=\"${steps[$SLURM_ARRAY_TASK_ID]}\"\n"
             << "if [ -z \"$step\" ]; then echo \"error: no step $SLURM_ARRAY_TASK_ID in " << name
             << ".steps\" >&2; exit 1; fi\n"
             << "export OMP_NUM_THREADS=" << threads_ << " OPENBLAS_NUM_THREADS=" << threads_ << "\n"
             << "exec " << shellQuoted(runner_) << " --out " << shellQuoted(plan_.out_dir) << " --run-step \"$step\"\n";
      if (!script) throw Error(base + ".sh: cannot write");
    }
    chmod((base + ".sh").c_str(), 0755);

    std::string array = "--array=0-" + std::to_string(steps.size() - 1);
    if (settings_.max_parallel > 0) array += "%" + std::to_string(settings_.max_parallel);
    std::vector<std::string> argv = {"sbatch",
                                     "--parsable",
                                     array,
                                     "--job-name=corimp-" + plan_.name,
                                     "--output=" + base + "_%a.out",
                                     "--chdir=" + plan_.out_dir,
                                     "--export=ALL",
                                     "--cpus-per-task=" + std::to_string(settings_.cpus_per_task),
                                     "--mem=" + settings_.mem,
                                     "--time=" + settings_.time};
    if (!settings_.partition.empty()) argv.push_back("--partition=" + settings_.partition);
    argv.insert(argv.end(), settings_.extra_args.begin(), settings_.extra_args.end());
    argv.push_back(base + ".sh");
    const CommandOutput result = runCommand(argv);
    const std::vector<std::string> out = lines(result.output);
    // --parsable: "<job id>" or, on a multi-cluster setup, "<job id>;<cluster>"
    const std::string job = out.empty() ? "" : out.back().substr(0, out.back().find(';'));
    if (result.exit_code != 0 || !allDigits(job)) {
      const std::string why = "sbatch " + array + " (" + name + ".sh) failed (exit " +
                              std::to_string(result.exit_code) + "): " + oneLine(result.output);
      if (!tasks_.empty()) scancel({});  // leave nothing of this run queued behind us
      throw Error(why);
    }
    for (std::size_t i = 0; i < steps.size(); ++i) {
      Task task;
      task.step = steps[i];
      task.array = job;
      task.index = static_cast<int>(i);
      task.output = base + "_" + std::to_string(i) + ".out";
      tasks_[key(job, task.index)] = task;
      waiting_.erase(steps[i]->id);
    }
  }

  // ---- watching ----
  static std::string key(const std::string& array, int index) { return array + "_" + std::to_string(index); }

  std::vector<std::string> arrays() const {
    std::set<std::string> ids;
    for (const auto& [name, task] : tasks_) ids.insert(task.array);
    return {ids.begin(), ids.end()};
  }

  /// The tasks of our arrays still queued, by "<array>_<index>"; false if squeue could not tell.
  bool queued(std::map<std::string, Queued>& out) {
    const CommandOutput result = runCommand({"squeue", "-h", "-r", "-j", joined(arrays()), "-o", "%F|%K|%t|%r"});
    if (result.exit_code != 0) {
      if (result.output.find("Invalid job id") != std::string::npos) return true;  // none of them known any more
      return false;
    }
    for (const std::string& line : lines(result.output)) {
      std::vector<std::string> fields;
      std::istringstream stream(line);
      for (std::string field; std::getline(stream, field, '|');) fields.push_back(field);
      if (fields.size() < 4) continue;
      for (const int index : taskIndices(fields[1])) out[key(fields[0], index)] = {fields[2], fields[3]};
    }
    return true;
  }

  void pollQueue() {
    std::map<std::string, Queued> queue;
    if (!queued(queue)) {
      if (!queueFailing_) {
        queueFailing_ = true;
        queueFailingSince_ = Clock::now();
      } else if (secondsSince(queueFailingSince_) > kQueueOutageSeconds) {
        throw Error("squeue has failed for " + std::to_string(static_cast<int>(kQueueOutageSeconds)) +
                    " s: cannot follow the run's Slurm jobs (" + joined(arrays()) + ")");
      }
      return;
    }
    queueFailing_ = false;

    std::vector<std::string> finished, hopeless;
    for (auto& [name, task] : tasks_) {
      const auto found = queue.find(name);
      if (found != queue.end()) {
        task.polls_gone = 0;
        const std::string& state = found->second.state;
        if (!task.seen_running && (state == "R" || state == "CG")) {
          task.seen_running = true;
          monitor_.stepStarted(*task.step);
        }
        if (state == "PD" && hopelessReasons().count(found->second.reason)) {
          if (hopeless.size() == 3) hopeless.push_back("...");
          if (hopeless.size() < 3) hopeless.push_back(name + " (" + found->second.reason + ")");
        }
        continue;
      }
      // Left the queue. Its status file is the outcome; give a shared filesystem one more poll to show it.
      const StepStatus status = readStepStatus(plan_, *task.step);
      if (status.state == StepState::Pending && !stopping_ && ++task.polls_gone < 2) continue;
      finish(task, status);
      finished.push_back(name);
    }
    for (const std::string& name : finished) tasks_.erase(name);
    if (!hopeless.empty()) {
      scancel({});
      throw Error("Slurm will never start " + joined(hopeless, ", ") + ": the request (cpus_per_task " +
                  std::to_string(settings_.cpus_per_task) + ", mem " + settings_.mem + ", time " + settings_.time +
                  (settings_.partition.empty() ? "" : ", partition " + settings_.partition) +
                  ") does not fit the cluster; the run's jobs were cancelled");
    }
  }

  /// The outcome of a task that left the queue.
  void finish(Task& task, StepStatus status) {
    const Step& step = *task.step;
    if (status.state == StepState::Done) {
      if (!task.seen_running) monitor_.stepStarted(step);
      done_.insert(step.id);
      monitor_.stepFinished(step, status);
      return;
    }
    if (stopping_ && status.state == StepState::Pending) {  // interrupted, or cancelled before it started
      if (task.seen_running) monitor_.stepFinished(step, status);
      return;
    }
    if (attempts_[step.id]++ < settings_.retries && !stopping_) {
      clearStepStatus(plan_, step);
      waiting_.insert(step.id);  // submitted again with the next ready steps
      return;
    }
    if (status.state == StepState::Pending) {  // no status file: the step process never wrote one
      status.state = StepState::Failed;
      status.exit_code = -1;
      status.error = "Slurm task " + key(task.array, task.index) + " ended without a status file" + slurmEnd(task) +
                     "; " + task.output + ": " + lastLine(task.output);
    }
    if (!task.seen_running) monitor_.stepStarted(step);
    failed_.insert(step.id);
    monitor_.stepFinished(step, status);
  }

  /// How Slurm says the task ended, while it still remembers (squeue -t all, else sacct if accounting is on).
  std::string slurmEnd(const Task& task) {
    const std::string id = key(task.array, task.index);
    const CommandOutput queue = runCommand({"squeue", "-h", "-t", "all", "-j", id, "-o", "%T %r"});
    const std::vector<std::string> seen = lines(queue.output);
    if (queue.exit_code == 0 && !seen.empty()) return " (" + seen.front() + ")";
    try {
      const CommandOutput acct = runCommand({"sacct", "-n", "-X", "-P", "-j", id, "-o", "State,ExitCode"});
      const std::vector<std::string> rows = lines(acct.output);
      if (acct.exit_code == 0 && !rows.empty()) return " (" + rows.front() + ")";
    } catch (const Error&) {
      // no sacct
    }
    return "";
  }

  // ---- stopping ----
  /// Queued tasks are cancelled; running ones get SIGINT in their step process (the batch step, which
  /// passes it on to the tool: a training writes its checkpoint) and end by themselves.
  void beginStop() {
    stopping_ = true;
    stopStarted_ = Clock::now();
    waiting_.clear();
    if (tasks_.empty()) return;
    scancel({"--state=PENDING"});
    scancel({"--signal=INT", "--batch"});
  }

  void scancel(std::vector<std::string> options) {
    std::vector<std::string> argv = {"scancel"};
    argv.insert(argv.end(), options.begin(), options.end());
    const std::vector<std::string> ids = arrays();
    argv.insert(argv.end(), ids.begin(), ids.end());
    runCommand(argv);  // exits 0 even for ids already gone; what stays queued shows in the next poll
  }

  const std::string& runner_;
  const SlurmSettings& settings_;
  const int threads_;
  const Plan& plan_;
  RunMonitor& monitor_;
  const std::string slurmDir_;
  std::set<std::string> waiting_, done_, failed_;  // failed: failed, or will never run because a dependency failed
  std::map<std::string, Task> tasks_;              // submitted and not yet seen to end, by "<array>_<index>"
  std::map<std::string, int> attempts_;            // failed attempts so far, by step id
  bool stopping_ = false, killed_ = false, queueFailing_ = false;
  Clock::time_point stopStarted_, queueFailingSince_;
};

}  // namespace

SlurmBackend::SlurmBackend(std::string runner, SlurmSettings settings, int threads_per_job)
    : runner_(std::move(runner)), settings_(std::move(settings)), threadsPerJob_(std::max(1, threads_per_job)) {}

void SlurmBackend::run(const Plan& plan, const std::vector<std::string>& pending, RunMonitor& monitor) {
  if (plan.out_dir.empty() || plan.out_dir[0] != '/')
    throw Error("--backend slurm: the run folder must be an absolute path on the cluster's shared filesystem, got '" +
                plan.out_dir + "'");
  SlurmRun(runner_, settings_, threadsPerJob_, plan, monitor).run(pending);
}

}  // namespace corimp::experiment
