#pragma once
// Behaviour datasets the way D4RL made them (scripts/generation/mujoco/collect_data.py): roll a
// policy out with sampled actions in 1000-step episodes, recording qpos/qvel before each step.

#include <cstdint>
#include <vector>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/progress_hooks.h"
#include "corimp/rl/policy.h"
#include "corimp/sim/mujoco_env.h"

namespace corimp {

/// \brief How many rows to collect and from which seed.
struct RolloutOptions {
  std::int64_t rows = 1000000;
  std::uint64_t seed = 0;        ///< env resets, policy noise and random actions all derive from it
  int max_episode_steps = 1000;  ///< D4RL's max_path
};

/// \brief Where a collection is, as its progress hooks see it (every 1000 rows).
struct RolloutProgress {
  std::int64_t rows = 0;        ///< rows appended so far
  std::int64_t total_rows = 0;  ///< RolloutOptions::rows
};

/// \brief What a collection produced.
struct RolloutSummary {
  std::int64_t rows = 0;
  std::int64_t terminals = 0;
  std::int64_t timeouts = 0;            ///< including the cut of the last, unfinished episode
  std::vector<double> episode_returns;  ///< returns of the episodes that ended by termination or time limit
};

/// The seed of the policy's action noise in a collection seeded with `seed`. sim_node seeds its policy and
/// its resets (episodeResetSeed) the same way, so that it rolls out the episodes make_dataset writes.
std::uint64_t policyNoiseSeed(std::uint64_t seed);
/// The reset seed of episode `episode` (0, 1, ...) of a collection seeded with `seed`.
std::uint64_t episodeResetSeed(std::uint64_t seed, std::int64_t episode);

/// Appends `options.rows` rows to `writer` (whose dims must be the env's, with qpos/qvel): actions
/// sampled from `policy` (ActionMode::Stochastic), or uniform in the action box if `policy` is null.
/// Per row, as collect_data.py: `timeouts` when the episode reaches max_episode_steps, else
/// `terminals` when the task ends it; observations / qpos / qvel before the step, next_observations
/// after it. The last row is marked a timeout if its episode is unfinished, so no episode of this
/// part runs into whatever is appended next. Every 1000 rows `progress` is told the count and its stop
/// polled: a stop ends the collection there with an Error (the caller's writer then leaves no file).
RolloutSummary collectRollouts(MujocoEnv& env, Policy* policy, const RolloutOptions& options, DatasetWriter& writer,
                               const ProgressHooks<RolloutProgress>& progress = {});

}  // namespace corimp
