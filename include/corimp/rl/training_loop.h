#pragma once
// The one training loop of every agent. Online (SAC, rlkit's loop): uniform random actions for the
// first warm-up steps, then one env step with a stochastic action and one update per step; a
// time-limit cut is stored as a non-terminal so the critic still bootstraps through it. Offline
// (TD3+BC, IQL): one update per step from a buffer filled from a dataset. Both evaluate with
// evaluatePolicy, log the curve, snapshot the actor at every evaluation and checkpoint for --resume.
//
// Files in out_dir: curve.csv / curve.json, checkpoint.h5 (agent, loop counters, random states),
// replay.h5 (online, optional; replay.h5.new while a checkpoint is written), snapshots/actor_<step>.h5,
// actor_best.h5 (best deterministic eval so far), actor_final.h5. A run killed at any moment resumes
// from its last checkpoint with the bits of an uninterrupted run (online: if replay.h5 is kept).
//
// Callers that show progress elsewhere (train_agent_node publishes it on a topic) pass progress.report;
// callers that can be interrupted pass progress.stop: the loop then stops between two updates,
// writes a checkpoint a resumed run continues from, and returns with TrainingSummary::stopped.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "corimp/data/progress_hooks.h"
#include "corimp/rl/agent.h"
#include "corimp/rl/env.h"
#include "corimp/rl/evaluation.h"
#include "corimp/rl/replay_buffer.h"

namespace corimp {

/// \brief Where a run is, as TrainingLoopConfig::progress sees it.
struct TrainingLoopProgress {
  enum class Event {
    Started,     ///< before the first step (of this process: a resumed run starts at its checkpoint)
    Progress,    ///< a progress line was due (every progress_seconds; printed unless print_progress is off)
    Evaluation,  ///< an evaluation finished; `evaluation` holds it
    Finished,    ///< total_steps reached, actor_final.h5 written
    Stopped      ///< progress.stop said stop; checkpoint.h5 written
  };
  Event event = Event::Progress;
  std::int64_t step = 0;
  std::int64_t total_steps = 0;
  double steps_per_second = 0.0;                        ///< since this process started (or resumed) the run
  std::vector<std::pair<std::string, double>> metrics;  ///< the agent's last update (losses, ...)
  const EvaluationResult* evaluation = nullptr;         ///< the latest evaluation; null before the first
  std::int64_t evaluation_step = -1;
  double best_score = 0.0;  ///< as TrainingSummary::best_score; best_step -1 before the first
  std::int64_t best_step = -1;
};

/// \brief Settings of a training run; online defaults are rlkit's examples/sac.py.
struct TrainingLoopConfig {
  std::int64_t total_steps = 1000000;  ///< env steps (online) or updates (offline) to reach
  std::int64_t warmup_steps = 1000;    ///< online: random actions before, and buffer size needed for, updates
  int batch_size = 256;
  std::int64_t eval_every = 5000;
  int eval_episodes = 10;
  std::int64_t checkpoint_every = 25000;
  std::uint64_t seed = 0;
  std::string out_dir;
  std::string env_name;            ///< recorded in policy files
  std::string command;             ///< the command line, recorded in policy files
  bool save_replay = true;         ///< online: checkpoint the replay buffer as replay.h5
  bool resume = false;             ///< continue from out_dir/checkpoint.h5 if it exists
  double progress_seconds = 10.0;  ///< seconds between progress lines
  bool print_progress = true;      ///< progress lines on stderr (train_agent --quiet turns them off)
  /// optional: told every event; stop polled before every step (true = stop and checkpoint)
  ProgressHooks<TrainingLoopProgress> progress;
};

/// \brief How a run ended.
struct TrainingSummary {
  std::int64_t steps = 0;
  EvaluationResult last_evaluation;
  double best_score = 0.0;  ///< best mean normalised score (mean return if the env is no D4RL task)
  std::int64_t best_step = -1;
  bool stopped = false;       ///< progress.stop ended the run before total_steps
  double wall_seconds = 0.0;  ///< training time, summed over the segments of a resumed run
};

/// Throws Error naming the setting if a step count, the episode count or the batch size is not
/// positive (warm-up may be 0) or no output directory is given.
void checkTrainingLoopConfig(const TrainingLoopConfig& config);

/// Trains `agent` until config.total_steps; online when `trainEnv` is given, else offline from
/// `buffer`. Throws Error as checkTrainingLoopConfig, or naming the file if a checkpoint cannot be
/// read or written.
TrainingSummary runTraining(Agent& agent, ReplayBuffer& buffer, Env* trainEnv, Env& evalEnv,
                            const TrainingLoopConfig& config);

}  // namespace corimp
