#pragma once
// D4RL's normalised score: where an episode return sits between a random and an expert policy.

#include <string>
#include <vector>

namespace corimp {

/// \brief D4RL's reference returns of one locomotion task (d4rl/infos.py REF_MIN_SCORE / REF_MAX_SCORE).
struct D4rlReference {
  double random_return;  ///< mean return of a uniformly random policy
  double expert_return;  ///< mean return of D4RL's expert SAC policy
};

/// The task names d4rlReference accepts: "halfcheetah", "hopper", "walker2d".
std::vector<std::string> d4rlTasks();

/// The reference returns of `env`; throws Error listing the valid names if `env` is unknown.
D4rlReference d4rlReference(const std::string& env);

/// 100 · (R − random) / (expert − random): 0 is random, 100 is D4RL's expert (the scale papers report).
double d4rlNormalizedScore(const std::string& env, double episode_return);

}  // namespace corimp
