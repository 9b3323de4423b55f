#pragma once
// run_experiment's whole job, for the tool and the ROS node alike: check the config, lay out the run
// folder, plan the cells, run the pending steps on a backend with progress, and write the results table.

#include <string>
#include <vector>

#include "corimp/data/progress_hooks.h"
#include "corimp/experiment/experiment_spec.h"
#include "corimp/experiment/plan.h"

namespace corimp::experiment {

struct RunnerOptions {
  std::string config_path;
  std::string out_dir;
  std::string backend = "local";  ///< local | slurm
  int jobs = 0;                   ///< local: steps at once; 0 = one per core
  bool background = false;        ///< local: steps at nice 19 in sessions of their own (SpawnOptions::background)
  bool resume = false;            ///< continue the run in out_dir (finished steps are kept)
  std::vector<unsigned> seeds;    ///< only these of the grids' seeds (a shard); empty = every seed
  ToolPaths tools;
  std::string runner_path;  ///< the run_experiment executable, which runs each step
  std::string source_dir;   ///< the package's source tree, for the commit in the results
  EnvActionDims envs;       ///< env -> action dims, for checking the config
};

struct Progress {
  int cells_total = 0, cells_done = 0, cells_failed = 0;
  int steps_total = 0, steps_done = 0, steps_failed = 0, steps_running = 0;
  double elapsed_seconds = 0.0;
  double eta_seconds = -1.0;  ///< -1: nothing measured yet
  std::string event;          ///< what just happened ("done impute-...", "FAILED train-...: ...")
  bool finished = false;
};

class ExperimentRunner {
 public:
  /// Reads and checks the config: any error is thrown before a file is written or a step starts.
  explicit ExperimentRunner(RunnerOptions options);

  /// Runs every pending step. Returns 0 when every cell is done, 1 when some failed, 130 when stopped.
  /// `progress.stop` is polled about ten times a second; `progress.report` gets every event and a tick every
  /// ten seconds.
  int run(const ProgressHooks<Progress>& progress);

  const Plan& plan() const { return plan_; }
  /// "paper: 2352 cells, 3150 steps, 3150 to run (6 dataset, 156 corrupt, 900 impute, 2088 train of 1000000 updates)"
  std::string describePlan() const;
  /// "cells 5/24 done, 0 failed · steps 20/71 done, 2 running · 12 min elapsed, ETA 45 min"
  static std::string describe(const Progress& progress);

 private:
  RunnerOptions options_;
  ExperimentSpec spec_;
  Plan plan_;
};

/// Runs one step of the plan in `out_dir` (what every backend launches). Returns its exit code.
int runPlannedStep(const std::string& out_dir, const std::string& step_id);

}  // namespace corimp::experiment
