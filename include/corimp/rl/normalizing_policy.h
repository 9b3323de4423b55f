#pragma once
// A policy trained on normalised states, acting on raw env observations: what loadPolicyFile
// returns for a file with state_mean / state_std, and what TD3+BC and IQL hand to evaluation.

#include <memory>

#include "corimp/rl/policy.h"
#include "corimp/rl/state_normalizer.h"

namespace corimp {

/// \brief Applies a StateNormalizer to each observation, then asks the wrapped actor.
class NormalizingPolicy : public Policy {
 public:
  /// Owns `actor`.
  NormalizingPolicy(std::unique_ptr<Policy> actor, StateNormalizer normalizer)
      : owned_(std::move(actor)), actor_(owned_.get()), normalizer_(std::move(normalizer)) {}
  /// Refers to `actor`, which must outlive this policy (a learner's own actor).
  NormalizingPolicy(Policy& actor, StateNormalizer normalizer) : actor_(&actor), normalizer_(std::move(normalizer)) {}

  int observationDim() const override { return actor_->observationDim(); }
  int actionDim() const override { return actor_->actionDim(); }
  const VectorF& act(const VectorF& observation, ActionMode mode) override {
    normalizer_.apply(observation, normalized_);
    return actor_->act(normalized_, mode);
  }
  void seedNoise(std::uint64_t seed) override { actor_->seedNoise(seed); }
  /// the actor's arrays plus state_mean / state_std
  void saveActor(ModelState& state) const override {
    actor_->saveActor(state);
    normalizer_.save(state);
  }
  const StateNormalizer& normalizer() const { return normalizer_; }

 private:
  std::unique_ptr<Policy> owned_;
  Policy* actor_;
  StateNormalizer normalizer_;
  VectorF normalized_;
};

}  // namespace corimp
