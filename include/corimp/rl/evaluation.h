#pragma once
// The one evaluation protocol every agent and tool uses (TD3_BC's eval_policy): a number of
// episodes on env seeds seed + 100 + episode, undiscounted returns, D4RL-normalised mean.

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "corimp/rl/env.h"
#include "corimp/rl/policy.h"

namespace corimp {

/// \brief Returns of the evaluation episodes and their summary.
struct EvaluationResult {
  std::vector<double> returns;  ///< one per episode
  std::vector<int> lengths;     ///< steps per episode
  double mean_return = 0.0;
  double std_return = 0.0;       ///< population std (numpy's default), as TD3_BC/CORL report
  bool has_normalized = false;   ///< the env is a D4RL task, so the normalised scores are set
  double mean_normalized = 0.0;  ///< 100 · (R − random) / (expert − random), averaged over episodes
  double std_normalized = 0.0;

  nlohmann::json toJson() const;
};

/// Runs `episodes` episodes of `policy` in `env`, episode k from env.reset(seed + 100 + k), until the
/// env reports termination or truncation (or `maxEpisodeSteps`, for envs without a time limit).
/// Stochastic mode seeds the policy noise with `seed` first, so the result repeats.
EvaluationResult evaluatePolicy(Env& env, Policy& policy, int episodes, std::uint64_t seed,
                                ActionMode mode = ActionMode::Deterministic, int maxEpisodeSteps = 1000);

}  // namespace corimp
