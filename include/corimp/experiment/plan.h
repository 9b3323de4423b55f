#pragma once
// An experiment as work to do: the cells (one row of the results table each) and the steps that make
// them (dataset -> corruption -> imputation -> agent training). A step shared by many cells — a dataset,
// a corruption, an imputation, the oracle's training — is one step, done once.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/experiment/experiment_spec.h"

namespace corimp::experiment {

/// One process to run: a tool invocation with the files it leaves when it succeeded.
struct Step {
  std::string id;                    ///< unique, readable: "impute-hopper-medium-n1000000-s0-c2-p0.7-block-s0-knn"
  std::string kind;                  ///< dataset | corrupt | impute | train
  std::string method;                ///< impute / train: the method
  std::string cost_class;            ///< steps of one class take about as long: "impute/corimp/<dataset>"
  std::vector<std::string> argv;     ///< argv[0] is the tool's absolute path
  std::vector<std::string> outputs;  ///< every one exists once the step succeeded
  std::vector<std::string> deps;     ///< ids of the steps whose outputs it reads
  int priority = 0;                  ///< higher first among ready steps (trainings are the long ones)
};

/// One grid point: one row of results.csv.
struct Cell {
  std::string id;
  std::string grid;
  std::string env;
  std::string quality;
  std::string dataset_kind;  ///< make_dataset | ros | file
  std::string dataset_name;  ///< "hopper-medium-n1000000-s0": names its files and steps
  int dataset_size = 0;      ///< make_dataset rows per policy (0 for the other sources)
  DimsChoice dims;
  double rate = 0.0;
  std::string pattern;
  double mean_burst = 10.0;  ///< burst pattern: mean drop-out length
  std::string method;
  std::string agent;  ///< empty: RMSE only
  unsigned seed = 0;
  std::int64_t steps = 0;             ///< agent updates
  std::vector<std::string> step_ids;  ///< every step the cell needs, in order
  std::string dataset_file, corrupted_file, corrupt_json, imputed_file, impute_json, agent_dir;
};

struct Plan {
  std::string name;
  std::string out_dir;
  std::vector<Step> steps;  ///< dependencies before dependents
  std::vector<Cell> cells;

  /// the step with this id; Error if none
  const Step& step(const std::string& id) const;
};

/// Where the tools are.
struct ToolPaths {
  std::string bin_dir;       ///< make_dataset, corrupt_dataset, impute_dataset, train_agent
  std::string scripts_dir;   ///< record_sim_dataset.py
  std::string policies_dir;  ///< <env>-<quality>.h5 for ros datasets
};

/// Every cell and step of `spec`, with their files under `out_dir` (cache/ for data, runs/ for agents).
Plan makePlan(const ExperimentSpec& spec, const std::string& out_dir, const ToolPaths& tools);

/// plan.json: what the step processes (`run_experiment --run-step`) read.
void writePlan(const Plan& plan, const std::string& path);
Plan readPlan(const std::string& path);

/// "0.7", "0.1": rates as they appear in names and tables.
std::string formatRate(double rate);

}  // namespace corimp::experiment
