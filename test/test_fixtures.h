#pragma once
// Small synthetic datasets and scratch paths for the unit tests.

#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "corimp/data/error.h"
#include "corimp/data/transitions.h"

namespace corimp::test {

/// The message of the Error `call` throws; "" if it throws none.
inline std::string errorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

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

/// Hopper's widths (11 x 3): random states, a0 and a1 uniform and a2 = (a0 + a1) / 2 (so an imputer
/// can learn it), a2 dropped in every third row as the paper's block pattern does, 100-step episodes.
inline Transitions gappyHopperDataset(Eigen::Index rows = 2000, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  Transitions t;
  t.observations.resize(rows, 11);
  t.actions.resize(rows, 3);
  t.rewards.resize(rows);
  t.terminals = FlagVector::Zero(rows);
  t.timeouts = FlagVector::Zero(rows);
  t.action_mask = ActionMask::Ones(rows, 3);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index s = 0; s < 11; ++s) t.observations(i, s) = normal(rng);
    const float a0 = uniform(rng), a1 = uniform(rng);
    t.actions.row(i) << a0, a1, 0.5f * (a0 + a1);
    t.rewards[i] = normal(rng);
    if (i % 100 == 99) t.timeouts[i] = 1;
    if (i % 3 == 0) {
      t.action_mask(i, 2) = 0;
      t.actions(i, 2) = 0.0f;  // the paper's convention: missing entries hold 0, the mask is the truth
    }
  }
  t.next_observations = t.observations;
  t.next_observations.topRows(rows - 1) = t.observations.bottomRows(rows - 1);
  t.metadata["env"] = "hopper";
  return t;
}

}  // namespace corimp::test
