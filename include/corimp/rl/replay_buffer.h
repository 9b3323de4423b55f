#pragma once
// Transitions for off-policy learners: a preallocated ring filled online (SAC) or once from a D4RL
// dataset (TD3+BC, IQL), sampled uniformly with replacement into a preallocated batch.
//
// For the agents built on it: an update reads one TransitionBatch (rows = batch size); `dones` is 1
// only for true terminations, never for time-limit cuts, so `(1 - dones)` is the bootstrap mask.

#include <cstdint>
#include <random>
#include <string>

#include "corimp/data/matrix.h"
#include "corimp/data/model_file.h"
#include "corimp/data/transitions.h"

namespace corimp {

/// \brief One minibatch, row i of every member belonging to the same transition.
struct TransitionBatch {
  MatrixF states;       ///< B x S
  MatrixF actions;      ///< B x A
  VectorF rewards;      ///< B
  MatrixF next_states;  ///< B x S
  VectorF dones;        ///< B, 1.0 = the episode terminated here (no bootstrap), else 0.0

  /// Sizes every member for `rows` transitions (allocates only when the shape changes).
  void resize(Eigen::Index rows, Eigen::Index stateDim, Eigen::Index actionDim);
  Eigen::Index rows() const { return states.rows(); }
};

/// \brief A fixed-capacity ring of transitions with seeded uniform sampling.
///
/// All storage is allocated at construction; add() overwrites the oldest transition once full.
class ReplayBuffer {
 public:
  ReplayBuffer(Eigen::Index capacity, Eigen::Index stateDim, Eigen::Index actionDim, std::uint64_t seed);

  /// Every row of `data` except time-limit cuts (timeouts that are not terminals), which D4RL's
  /// qlearning_dataset drops because their next state belongs to no episode it knows; capacity =
  /// the rows kept. Throws Error naming `source` if nothing is left.
  ReplayBuffer(const Transitions& data, std::uint64_t seed, const std::string& source = "dataset");

  /// Appends one transition; `terminal` = the task ended the episode (not the time limit).
  void add(const VectorF& state, const VectorF& action, float reward, const VectorF& nextState, bool terminal);

  /// Fills `batch` with `rows` transitions drawn uniformly with replacement (np.random.randint, as
  /// TD3_BC's utils.py); throws Error if the buffer is empty.
  void sample(Eigen::Index rows, TransitionBatch& batch);

  /// action and next state of the transition added `age` add() calls ago (0 = the latest; age < size()):
  /// what a resumed online run replays to bring its env back to the episode in progress
  VectorF recentAction(Eigen::Index age) const { return actions_.row(recentRow(age)).transpose(); }
  VectorF recentNextState(Eigen::Index age) const { return nextStates_.row(recentRow(age)).transpose(); }

  Eigen::Index size() const { return size_; }
  Eigen::Index capacity() const { return states_.rows(); }
  Eigen::Index stateDim() const { return states_.cols(); }
  Eigen::Index actionDim() const { return actions_.cols(); }

  /// The stored transitions (oldest first is not kept: rows in ring order) plus the write position
  /// and the sampler's random state, so a resumed run samples as the uninterrupted one would.
  void save(ModelState& state) const;
  /// Restores what save() wrote; throws Error if the dims differ or it holds more than capacity().
  void load(const ModelState& state);

  /// Only the sampler's random state (an offline buffer's transitions come from the dataset again): what
  /// an offline run's checkpoint needs to sample, after a resume, the minibatches it would have.
  void saveSampler(ModelState& state) const;
  void loadSampler(const ModelState& state);

 private:
  MatrixF states_;
  MatrixF actions_;
  VectorF rewards_;
  MatrixF nextStates_;
  VectorF dones_;
  Eigen::Index size_ = 0;
  Eigen::Index next_ = 0;  ///< ring position the next add() writes
  std::mt19937_64 rng_;

  Eigen::Index recentRow(Eigen::Index age) const { return (next_ - 1 - age + capacity()) % capacity(); }
};

}  // namespace corimp
