#include "corimp/experiment/experiment_runner.h"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/experiment/local_backend.h"
#include "corimp/experiment/process.h"
#include "corimp/experiment/results_table.h"
#include "corimp/experiment/slurm_backend.h"
#include "corimp/experiment/step_runner.h"

namespace corimp::experiment {
namespace {

using Clock = std::chrono::steady_clock;

std::string firstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

/// The commit the binaries were built from (the source tree's HEAD) and whether the tree had changes.
void addCommit(const std::string& source_dir, nlohmann::json& info) {
  info["commit"] = "unknown";
  info["dirty"] = nullptr;
  try {
    const CommandOutput head = runCommand({"git", "-C", source_dir, "rev-parse", "HEAD"});
    if (head.exit_code != 0) return;
    info["commit"] = firstLine(head.output);
    const CommandOutput status = runCommand({"git", "-C", source_dir, "status", "--porcelain", "--untracked-files=no"});
    info["dirty"] = status.exit_code == 0 && !status.output.empty();
  } catch (const Error&) {
    // no git: the commit stays unknown
  }
}

std::string cpuModel() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model;
  bool avx512 = false;
  while (std::getline(cpuinfo, line)) {
    if (model.empty() && line.rfind("model name", 0) == 0) model = line.substr(line.find(':') + 2);
    if (line.rfind("flags", 0) == 0 && line.find(" avx512f") != std::string::npos) avx512 = true;
  }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, avx512f " +
         (avx512 ? "yes" : "no");
}

/// Estimates how long the steps left will take from the steps measured so far: those of the same class
/// (kind, method and dataset), else of the same kind and method, else of the same kind.
class StepClock {
 public:
  void measured(const Step& step, double seconds) {
    for (const std::string& key : keys(step)) {
      auto& [sum, count] = seconds_[key];
      sum += seconds;
      ++count;
    }
  }

  /// -1 when no step of its kind has been measured
  double estimate(const Step& step) const {
    for (const std::string& key : keys(step)) {
      const auto found = seconds_.find(key);
      if (found != seconds_.end()) return found->second.first / found->second.second;
    }
    return -1.0;
  }

 private:
  static std::vector<std::string> keys(const Step& step) {
    return {step.cost_class, step.kind + "/" + step.method, step.kind};
  }
  std::map<std::string, std::pair<double, int>> seconds_;
};

/// Tracks the run for the progress lines and keeps results.csv up to date as steps finish.
class Monitor : public RunMonitor {
 public:
  Monitor(const Plan& plan, const nlohmann::json& run_info, int slots, const ProgressHooks<Progress>& hooks)
      : plan_(plan), runInfo_(run_info), slots_(std::max(1, slots)), hooks_(hooks), start_(Clock::now()) {
    for (const Step& step : plan.steps) {
      const StepStatus status = readStepStatus(plan, step);
      if (status.state == StepState::Done) {
        done_.insert(step.id);
        clock_.measured(step, status.seconds);
      }
    }
  }

  void stepStarted(const Step& step) override { running_[step.id] = Clock::now(); }

  void stepFinished(const Step& step, const StepStatus& status) override {
    running_.erase(step.id);
    std::ostringstream event;
    if (status.state == StepState::Done) {
      done_.insert(step.id);
      clock_.measured(step, status.seconds);
      event << "done " << step.id << " (" << std::lround(status.seconds) << " s)";
    } else if (status.state == StepState::Failed) {
      failed_.insert(step.id);
      event << "FAILED " << step.id << ": " << status.error;
    } else {
      event << "stopped " << step.id;
    }
    writeResults(plan_, runInfo_);
    send(event.str());
  }

  void tick() override {
    if (Clock::now() - lastReport_ >= std::chrono::seconds(10)) send("");
  }

  bool stopRequested() const override { return hooks_.stopRequested(); }

  Progress progress(const std::string& event) const {
    Progress progress;
    progress.event = event;
    progress.steps_total = static_cast<int>(plan_.steps.size());
    progress.steps_done = static_cast<int>(done_.size());
    progress.steps_failed = static_cast<int>(failed_.size());
    progress.steps_running = static_cast<int>(running_.size());
    progress.cells_total = static_cast<int>(plan_.cells.size());
    for (const Cell& cell : plan_.cells) {
      bool all_done = true, any_failed = false;
      for (const std::string& id : cell.step_ids) {
        all_done &= done_.count(id) > 0;
        any_failed |= failed_.count(id) > 0;
      }
      progress.cells_done += all_done;
      progress.cells_failed += any_failed;
    }
    progress.elapsed_seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    progress.eta_seconds = eta();
    return progress;
  }

 private:
  /// the work left spread over the slots: the steps not started plus what the running ones still need
  double eta() const {
    double left = 0.0;
    for (const Step& step : plan_.steps) {
      if (done_.count(step.id) || failed_.count(step.id)) continue;
      const double estimate = clock_.estimate(step);
      if (estimate < 0) return -1.0;
      const auto running = running_.find(step.id);
      const double spent =
          running == running_.end() ? 0.0 : std::chrono::duration<double>(Clock::now() - running->second).count();
      left += std::max(0.0, estimate - spent);
    }
    return left / slots_;
  }

  void send(const std::string& event) {
    lastReport_ = Clock::now();
    hooks_.tell(progress(event));
  }

  const Plan& plan_;
  const nlohmann::json& runInfo_;
  int slots_;
  const ProgressHooks<Progress>& hooks_;
  StepClock clock_;
  Clock::time_point start_;
  Clock::time_point lastReport_ = Clock::now();
  std::set<std::string> done_, failed_;
  std::map<std::string, Clock::time_point> running_;
};

std::string minutes(double seconds) {
  std::ostringstream text;
  if (seconds < 90)
    text << std::lround(seconds) << " s";
  else if (seconds < 5400)
    text << std::lround(seconds / 60) << " min";
  else
    text << std::round(seconds / 360) / 10 << " h";
  return text.str();
}

}  // namespace

ExperimentRunner::ExperimentRunner(RunnerOptions options) : options_(std::move(options)) {
  if (options_.backend != "local" && options_.backend != "slurm")
    throw Error("--backend: '" + options_.backend + "' is not a backend (local or slurm)");
  if (options_.background && options_.backend != "local")
    throw Error("--background is for the local backend: on Slurm, the partition and sbatch set the priority");
  spec_ = loadExperimentSpec(options_.config_path, options_.envs);
  if (!options_.seeds.empty()) keepSeeds(spec_, options_.seeds);
  if (options_.jobs <= 0) options_.jobs = std::max(1u, std::thread::hardware_concurrency() / spec_.threads_per_job);
  const std::string out = std::filesystem::absolute(options_.out_dir).lexically_normal().string();
  options_.out_dir = out.size() > 1 && out.back() == '/' ? out.substr(0, out.size() - 1) : out;
  if (std::filesystem::exists(options_.out_dir + "/plan.json") && !options_.resume)
    throw Error(options_.out_dir + ": holds a run already (plan.json); pass --resume to continue it");
  plan_ = makePlan(spec_, options_.out_dir, options_.tools);
}

int ExperimentRunner::run(const ProgressHooks<Progress>& progress) {
  const std::string& out = options_.out_dir;
  std::filesystem::create_directories(out + "/steps");
  writeFileAtomically(out + "/config.yaml", spec_.yaml_text);
  writePlan(plan_, out + "/plan.json");

  nlohmann::json run_info = {
      {"experiment", spec_.name}, {"config", options_.config_path},           {"backend", options_.backend},
      {"jobs", options_.jobs},    {"threads_per_job", spec_.threads_per_job}, {"machine", cpuModel()}};
  addCommit(options_.source_dir, run_info);
  run_info["versions"] = nlohmann::json::object();
  for (const char* tool : {"make_dataset", "corrupt_dataset", "impute_dataset", "train_agent"}) {
    const CommandOutput version = runCommand({options_.tools.bin_dir + "/" + tool, "--version"});
    if (version.exit_code != 0)
      throw Error(options_.tools.bin_dir + "/" + tool + " --version failed: " + version.output);
    run_info["versions"][tool] = firstLine(version.output);
  }
  run_info["version"] = run_info["versions"]["train_agent"];

  // What is left: every step not done. A failed step of an earlier invocation is tried again.
  std::vector<std::string> pending;
  for (const Step& step : plan_.steps) {
    const StepStatus status = readStepStatus(plan_, step);
    if (status.state == StepState::Failed) clearStepStatus(plan_, step);
    if (status.state != StepState::Done) pending.push_back(step.id);
  }

  // Wall time over every invocation of this run (a resumed run adds to it).
  double earlier_seconds = 0.0;
  {
    std::ifstream previous(out + "/results.json");
    if (previous) {
      try {
        earlier_seconds = nlohmann::json::parse(previous).value("wall_seconds", 0.0);
      } catch (const nlohmann::json::exception&) {
      }
    }
  }
  const auto start = Clock::now();
  run_info["wall_seconds"] = earlier_seconds;

  std::unique_ptr<Backend> backend;
  if (options_.backend == "slurm")
    backend = std::make_unique<SlurmBackend>(options_.runner_path, spec_.slurm, spec_.threads_per_job);
  else
    backend =
        std::make_unique<LocalBackend>(options_.runner_path, options_.jobs, spec_.threads_per_job, options_.background);

  Monitor monitor(plan_, run_info, options_.backend == "slurm" ? static_cast<int>(pending.size()) : options_.jobs,
                  progress);
  writeResults(plan_, run_info);
  progress.tell(monitor.progress("plan: " + std::to_string(plan_.cells.size()) + " cells, " +
                                 std::to_string(plan_.steps.size()) + " steps, " + std::to_string(pending.size()) +
                                 " to run on " + backend->name() + " (" + out + ")"));
  backend->run(plan_, pending, monitor);

  run_info["wall_seconds"] = earlier_seconds + std::chrono::duration<double>(Clock::now() - start).count();
  writeResults(plan_, run_info);
  Progress last = monitor.progress("");
  last.finished = true;
  last.event =
      progress.stopRequested() ? "stopped: run again with --resume to continue" : "finished: " + out + "/results.csv";
  progress.tell(last);
  if (progress.stopRequested()) return 130;
  return last.cells_done == last.cells_total ? 0 : 1;
}

std::string ExperimentRunner::describePlan() const {
  std::map<std::string, int> pending;
  int total_pending = 0;
  for (const Step& step : plan_.steps)
    if (readStepStatus(plan_, step).state != StepState::Done) {
      ++pending[step.kind];
      ++total_pending;
    }
  std::ostringstream text;
  text << plan_.name << ": " << plan_.cells.size() << " cells, " << plan_.steps.size() << " steps, " << total_pending
       << " to run (";
  bool first = true;
  for (const char* kind : {"dataset", "corrupt", "impute", "train"}) {
    text << (first ? "" : ", ") << pending[kind] << " " << kind;
    first = false;
  }
  text << " of " << spec_.agent.loop.total_steps << " updates) in " << options_.out_dir;
  return text.str();
}

std::string ExperimentRunner::describe(const Progress& p) {
  std::ostringstream text;
  text << "cells " << p.cells_done << "/" << p.cells_total << " done, " << p.cells_failed << " failed · steps "
       << p.steps_done << "/" << p.steps_total << " done, " << p.steps_running << " running, "
       << (p.steps_total - p.steps_done - p.steps_failed - p.steps_running) << " left · " << minutes(p.elapsed_seconds)
       << " elapsed";
  if (!p.finished) text << ", ETA " << (p.eta_seconds < 0 ? std::string("?") : minutes(p.eta_seconds));
  return text.str();
}

int runPlannedStep(const std::string& out_dir, const std::string& step_id) {
  const Plan plan = readPlan(out_dir + "/plan.json");
  return runStep(plan, plan.step(step_id));
}

}  // namespace corimp::experiment
