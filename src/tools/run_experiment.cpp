// run_experiment: the paper's grid (env x dataset x missing dims x rate x pattern x imputer x agent x seed)
// from one YAML file, on this machine (--backend local, --jobs at a time) or on a Slurm cluster. Each cell
// makes or reuses its dataset, corrupts it, repairs it, trains and scores the agent; DIR/results.csv holds
// one row per cell. Re-running with --resume skips what is done and resumes interrupted trainings.
#include <filesystem>
#include <iostream>

#include "corimp/experiment/experiment_runner.h"
#include "corimp/experiment/process.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Run an experiment grid from a YAML file; one results row per cell in OUT/results.csv",
               "run_experiment"};
  corimp::experiment::RunnerOptions options;
  std::string step;
  bool quiet = false, dry_run = false;
  app.add_option("--config", options.config_path, "experiment file (config/experiment_*.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--out", options.out_dir, "run folder: plan, cached data, agent runs, results.csv")->required();
  app.add_option("--backend", options.backend, "local (this machine) or slurm (sbatch --array)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->default_val("local");
  app.add_option("--jobs", options.jobs, "local: steps run at once (default: one per core)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--background", options.background,
               "local: run the steps at nice 19, each in a session of its own whose autogroup is at nice 19 too, "
               "so the run can go on beside other work (ROS nodes included)");
  app.add_option("--seeds", options.seeds,
                 "run only these of the grids' seeds, e.g. 3,4 (a shard; experiment_report.py merges the folders)")
      ->delimiter(',');
  app.add_flag("--resume", options.resume, "continue the run in --out: finished steps are kept, failed ones retried");
  app.add_flag("--quiet", quiet, "no progress lines on stderr");
  app.add_flag("--dry-run", dry_run, "check the config, print what would run, write nothing");
  app.add_option("--run-step", step, "(what backends launch) run one step of the plan in --out")->group("");
  return corimp::tools::runTool(app, argc, argv, [&] {
    if (!step.empty()) {
      const int code = corimp::experiment::runPlannedStep(options.out_dir, step);
      if (code != 0) std::exit(code);
      return;
    }
    if (options.config_path.empty()) throw corimp::Error("--config is required");
    const std::filesystem::path bin = std::filesystem::path(corimp::experiment::selfExecutable()).parent_path();
    options.tools.bin_dir = bin.string();
    options.tools.scripts_dir = std::string(CORIMP_SOURCE_DIR) + "/scripts";
    options.tools.policies_dir = std::string(CORIMP_SOURCE_DIR) + "/policies";
    options.runner_path = corimp::experiment::selfExecutable();
    options.source_dir = CORIMP_SOURCE_DIR;
    options.envs = corimp::envActionDims();
    if (dry_run) options.resume = true;  // looking at a run folder changes nothing in it
    corimp::experiment::ExperimentRunner runner(options);
    if (dry_run) {
      std::cout << runner.describePlan() << std::endl;
      return;
    }
    corimp::tools::installStopHandlers();
    corimp::ProgressHooks<corimp::experiment::Progress> hooks;
    hooks.report = [&](const corimp::experiment::Progress& progress) {
      if (quiet && !progress.finished) return;
      if (!progress.event.empty()) std::cerr << "run_experiment: " << progress.event << "\n";
      std::cerr << "run_experiment: " << corimp::experiment::ExperimentRunner::describe(progress) << std::endl;
    };
    hooks.stop = [] { return corimp::tools::stopFlag().load(); };
    const int code = runner.run(hooks);
    if (code != 0) std::exit(code);
  });
}
