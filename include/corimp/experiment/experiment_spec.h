#pragma once
// An experiment as its YAML file states it (config/experiment_*.yaml): grids of settings whose product
// is the set of cells, plus the imputer, agent and Slurm settings every cell shares.

#include <map>
#include <string>
#include <vector>

#include "corimp/impute/imputer_training.h"
#include "corimp/rl/agent_training.h"

namespace corimp::experiment {

/// Which action dims a cell drops: a list (given, or drawn once from the grid's dims_seed: the paper's
/// protocol), or a count drawn from each cell's seed (dims_per_seed).
struct DimsChoice {
  int count = 0;          ///< number of dims dropped
  std::vector<int> list;  ///< the dims themselves; empty = draw `count` of them from the cell's seed
};

/// Where a grid's datasets come from.
struct DatasetSource {
  std::string kind = "make_dataset";  ///< make_dataset (MuJoCo rollouts) | ros (sim_node -> rosbag -> bag_to_hdf5)
                                      ///< | file (a D4RL-layout file of the env, e.g. from D4RL or a robot)
  std::string path;                   ///< file: the dataset
  int size = 1000000;                 ///< rows per policy (make_dataset --size)
  int episodes = 0;                   ///< ros: episodes recorded (1000 steps at most each)
  double real_time_factor = 2.0;      ///< ros: sim speed; faster than rosbag record keeps up with loses episodes
  unsigned seed = 0;                  ///< seed of the rollouts; fixed across cell seeds, as D4RL's files are
};

/// One grid: every combination of its lists is a cell.
struct GridSpec {
  std::string name;
  std::vector<std::string> envs;
  std::vector<std::string> qualities;
  DatasetSource dataset;
  /// per env: the dims choices (a "1..C-1" entry expands to counts 1 .. actionDim - 1), counts resolved to
  /// lists from dims_seed unless dims_per_seed
  std::map<std::string, std::vector<DimsChoice>> dims;
  bool dims_per_seed = false;  ///< each cell's seed draws its dims (mixes the choice of dims into the spread)
  unsigned dims_seed = 0;      ///< the seed every count's dims are drawn from, once per env
  std::vector<double> rates;
  std::vector<std::string> patterns;
  double mean_burst = 10.0;
  std::vector<std::string> methods;
  std::vector<std::string> agents;  ///< empty: RMSE-only cells (no training)
  std::vector<unsigned> seeds;
};

/// Settings of the repairs: impute_dataset's own options (forEachImputerOption; the YAML keys are their param
/// names), from the experiment's defaults (experimentImputerSettings), and the context corimp_ctx sees.
struct ExperimentImputerSettings {
  ImputerSettings options = experimentImputerSettings();
  std::string context = "transition";  ///< impute_dataset --context: transition, state or none
};

/// \brief An agent setting the plan sets for each cell, which an experiment's `agent:` section therefore may not.
struct PerCellAgentSetting {
  const char* param;   ///< its forEachAgentTrainingOption param
  const char* set_by;  ///< where each cell's value comes from, for the error and the reader
};

/// algo, env, seed, data, out_dir, resume, drop_incomplete_actions and missing_as, each with where it comes from.
const std::vector<PerCellAgentSetting>& perCellAgentSettings();

/// Whether an experiment's `agent:` section takes `option`, under its param name: every setting with a train_agent
/// flag that td3bc or iql (the agents a grid may name) reads, but the per-cell ones. That is the loop's steps,
/// eval_every, eval_episodes and checkpoint_every and every TD3+BC, IQL and offline hyper-parameter; SAC's and
/// the online loop's (warmup, replay_size, replay_checkpoint) would do nothing in an experiment.
bool experimentSetsAgentOption(const AgentTrainingOption& option);

/// Resources of one Slurm array task, and how the runner treats the queue.
struct SlurmSettings {
  std::string partition;  ///< empty: the cluster's default
  int cpus_per_task = 1;
  std::string mem = "4G";
  std::string time = "24:00:00";
  int max_parallel = 0;  ///< at most this many tasks at once (sbatch --array=...%N); 0 = no limit
  int retries = 2;       ///< resubmissions of a failed task
  double poll_seconds = 10.0;
  std::vector<std::string> extra_args;  ///< passed to sbatch as they are (e.g. --account=lab)
};

struct ExperimentSpec {
  std::string name;
  std::string source;       ///< the file it came from
  std::string yaml_text;    ///< its text, copied into the run folder
  int threads_per_job = 1;  ///< GEMM threads of each cell process
  ExperimentImputerSettings imputer;
  /// train_agent's settings every training shares (the `agent:` section over the tool's defaults: 1M steps,
  /// eval_every 5000, 10 episodes, checkpoint_every 25000, the papers' hyper-parameters); the plan sets the
  /// per-cell ones
  AgentTrainingSettings agent;
  SlurmSettings slurm;
  std::vector<GridSpec> grids;
};

/// The action dims of each env the spec may name (the tool asks MuJoCo; tests pass their own).
using EnvActionDims = std::map<std::string, int>;

/// Every method a cell may use: oracle (the complete data), every imputer impute_dataset has (imputerMethods: the
/// paper's zero, mean, mice = "LR", knn, corimp and ours) and the discard baseline.
const std::vector<std::string>& knownMethods();

/// Parses and checks an experiment file. Any unknown key, unknown env / quality / method / agent /
/// pattern, rate outside [0, 1] or more dims than an env can drop is one Error naming the key.
ExperimentSpec parseExperimentSpec(const std::string& yaml_text, const std::string& source, const EnvActionDims& envs);
ExperimentSpec loadExperimentSpec(const std::string& path, const EnvActionDims& envs);

/// Keeps only `seeds` of every grid (a shard of the experiment: run_experiment --seeds 3,4); a grid holding
/// none of them is dropped. Error naming the seed if one is in no grid.
void keepSeeds(ExperimentSpec& spec, const std::vector<unsigned>& seeds);

}  // namespace corimp::experiment
