#pragma once
// One agent training run from its settings: what train_agent (from flags) and train_agent_node (from
// ROS params) both do once the settings are read, so the tool and the node cannot drift apart. The
// constructor checks everything and reads the dataset, so bad input fails before any training; run()
// goes through the one training loop (rl/training_loop.h).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "corimp/rl/agent.h"
#include "corimp/rl/env.h"
#include "corimp/rl/iql.h"
#include "corimp/rl/offline_dataset.h"
#include "corimp/rl/replay_buffer.h"
#include "corimp/rl/sac.h"
#include "corimp/rl/td3_bc.h"
#include "corimp/rl/training_loop.h"

namespace corimp {

/// \brief Every setting of a run; defaults are train_agent's (each algorithm's paper defaults).
struct AgentTrainingSettings {
  std::string algo;                       ///< sac (online) | td3bc | iql (offline, from `data`)
  TrainingLoopConfig loop;                ///< loop.env_name names the env; batch_size is set from the algorithm's
  // ---- offline (td3bc, iql) ----
  std::string data;                       ///< D4RL-format HDF5 file: raw, corrupted or repaired
  std::string missing_as = "none";        ///< how a file without action_mask marks missing actions
  bool drop_incomplete_actions = false;   ///< the "discard" baseline
  bool normalize_states = true;
  Td3BcConfig td3bc;
  int td3bc_batch = 256;
  IqlConfig iql;                          ///< iql.max_steps is set to loop.total_steps
  int iql_batch = 256;
  bool iql_scale_rewards = true;          ///< r * 1000 / (max - min episode return)
  // ---- online (sac) ----
  SacConfig sac;
  std::int64_t replay_size = 1000000;
};

/// The algorithm names AgentTraining accepts.
const std::vector<std::string>& agentAlgorithms();

/// \brief How a run ended.
struct AgentTrainingResult {
  TrainingSummary summary;
  nlohmann::json summary_json;  ///< finished offline runs: what out_dir/summary.json holds; null otherwise
};

/// \brief A checked, ready run: the agent, its replay buffer and (offline) the prepared dataset.
class AgentTraining {
 public:
  /// Throws Error naming the setting or file: unknown algorithm, a non-positive count, a dataset that
  /// cannot be read or does not fit `evalEnv`. Online (sac) trains in `trainEnv`, which must be given.
  AgentTraining(AgentTrainingSettings settings, Env& evalEnv, Env* trainEnv);
  ~AgentTraining();

  bool offline() const { return settings_.algo != "sac"; }
  /// one line for logs: what the run trains on
  std::string description() const;
  /// Trains (resuming if settings.loop.resume). A finished offline run writes out_dir/summary.json:
  /// the final score (mean of the last five evaluations of the curve), best score, dataset facts.
  AgentTrainingResult run();

 private:
  AgentTrainingSettings settings_;
  Env& evalEnv_;
  Env* trainEnv_;
  OfflineData prepared_;
  DatasetReadReport report_;
  std::unique_ptr<ReplayBuffer> buffer_;
  std::unique_ptr<Agent> agent_;
};

}  // namespace corimp
