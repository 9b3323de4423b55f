#pragma once
// What the training loop (rl/training_loop.h) and train_agent need from a learning algorithm, so
// SAC (online) and TD3+BC / IQL (offline) share one loop, one evaluation and one file layout.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "corimp/data/model_file.h"
#include "corimp/rl/policy.h"
#include "corimp/rl/replay_buffer.h"
#include "corimp/rl/state_normalizer.h"

namespace corimp {

/// \brief A learner updated from minibatches, with an actor and a resumable state.
class Agent {
 public:
  virtual ~Agent() = default;
  /// "sac", "td3bc", "iql": recorded in policy files and checkpoints
  virtual std::string algorithm() const = 0;
  /// one gradient update (all of the algorithm's networks) from `batch`
  virtual void update(const TransitionBatch& batch) = 0;
  /// the actor being trained, acting on raw env observations (normalising them itself if needed)
  virtual Policy& policy() = 0;
  /// what policy() applies to observations before its actor; recorded in policy files
  virtual StateNormalizer stateNormalizer() const { return {}; }
  /// scalars of the last update (losses, α, mean Q ...), for the learning curve
  virtual std::vector<std::pair<std::string, double>> lastMetrics() const = 0;
  /// updates done so far
  virtual std::int64_t updates() const = 0;
  /// every network, optimiser moment and counter a resume needs
  virtual void saveCheckpoint(ModelState& state) const = 0;
  /// restores saveCheckpoint(); throws Error naming the missing or misshapen array
  virtual void loadCheckpoint(const ModelState& state) = 0;
};

}  // namespace corimp
