#pragma once
// Small synthetic datasets and scratch paths for the unit tests.

#include <filesystem>
#include <random>
#include <string>

#include "corimp/data/transitions.h"

namespace corimp::test {

/// A fresh empty directory under the test's working directory.
inline std::string scratchDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::current_path() / ("scratch_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// `episodes` episodes of `length` steps with correlated actions in [-1, 1]; the last step of each
/// episode is a timeout, except every third episode, which ends in a terminal.
inline Transitions syntheticDataset(int episodes, int length, int state_dim, int action_dim, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  const int n = episodes * length;
  Transitions t;
  t.observations.resize(n, state_dim);
  t.actions.resize(n, action_dim);
  t.rewards.resize(n);
  t.terminals = FlagVector::Zero(n);
  t.timeouts = FlagVector::Zero(n);
  for (int i = 0; i < n; ++i) {
    for (int s = 0; s < state_dim; ++s) t.observations(i, s) = normal(rng);
    const float z = normal(rng);
    for (int a = 0; a < action_dim; ++a) t.actions(i, a) = std::tanh(0.8f * z * (a % 2 ? -1 : 1) + 0.3f * normal(rng));
    t.rewards[i] = normal(rng);
    if (i % length == length - 1) ((i / length) % 3 == 2 ? t.terminals : t.timeouts)[i] = 1;
  }
  t.next_observations = t.observations;
  t.next_observations.topRows(n - 1) = t.observations.bottomRows(n - 1);
  t.action_mask = ActionMask::Ones(n, action_dim);
  t.metadata["env"] = "synthetic";
  return t;
}

}  // namespace corimp::test
