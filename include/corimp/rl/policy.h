#pragma once
// What evaluation, dataset collection and the live tools need from a trained actor: an action for
// one raw env observation. Every algorithm's actor implements it; policy_file.h stores and loads it.

#include <cstdint>
#include <string>

#include "corimp/data/matrix.h"
#include "corimp/data/model_file.h"

namespace corimp {

/// \brief Which action a stochastic policy returns.
enum class ActionMode {
  Deterministic,  ///< the distribution's mode (rlkit's MakeDeterministic: tanh of the mean); evaluation
  Stochastic,     ///< a sample (D4RL's collect_data.py: `distr.sample()`); exploration, datasets
};

/// \brief An actor acting on single observations.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual int observationDim() const = 0;
  virtual int actionDim() const = 0;
  /// the action for `observation` (as the env returns it); valid until the next act()
  virtual const VectorF& act(const VectorF& observation, ActionMode mode) = 0;
  /// restarts the noise of stochastic actions, so rollouts repeat from a seed
  virtual void seedNoise(std::uint64_t seed) = 0;
  /// the actor's weights and a "policy_class" attribute naming how loadPolicyFile rebuilds it
  virtual void saveActor(ModelState& state) const = 0;
};

}  // namespace corimp
