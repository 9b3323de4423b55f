#pragma once
// The actor TD3+BC trains and the one IQL evaluates: a = tanh(MLP(s)), actions in [-1, 1].

#include <cstdint>
#include <memory>
#include <vector>

#include "corimp/nn/mlp.h"
#include "corimp/rl/policy.h"

namespace corimp {

/// \brief A deterministic tanh-MLP actor: the learners train network(), evaluation calls act().
///
/// act() runs the same network on one row, so it must not fall between a learner's forward and
/// backward (the trainers act only between updates).
class DeterministicActor : public Policy {
 public:
  /// Linear-ReLU layers of `hiddenSizes`, then Linear-Tanh; PyTorch's default init from `seed`.
  DeterministicActor(int observationDim, int actionDim, const std::vector<int>& hiddenSizes, std::uint64_t seed);

  /// Rebuilds an actor saved by saveActor(); throws Error naming the missing or misshapen array.
  static std::unique_ptr<DeterministicActor> fromState(const ModelState& state);

  nn::Mlp& network() { return network_; }
  const nn::Mlp& network() const { return network_; }
  const std::vector<int>& hiddenSizes() const { return hiddenSizes_; }

  // ---- Policy ----
  int observationDim() const override { return static_cast<int>(network_.inputDim()); }
  int actionDim() const override { return static_cast<int>(network_.outputDim()); }
  /// π(observation); both modes give it, the actor has no noise of its own
  const VectorF& act(const VectorF& observation, ActionMode mode) override;
  void seedNoise(std::uint64_t) override {}
  /// arrays "actor/layer<k>/*"; attributes policy_class = deterministic_tanh, hidden_sizes,
  /// observation_dim, action_dim
  void saveActor(ModelState& state) const override;

 private:
  std::vector<int> hiddenSizes_;
  nn::Mlp network_;
  MatrixF row_;  ///< 1 x S input of act()
  VectorF action_;
};

}  // namespace corimp
