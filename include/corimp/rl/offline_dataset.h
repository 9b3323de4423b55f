#pragma once
// How a D4RL-format dataset (raw, corrupted or repaired) becomes what an offline learner trains on:
// the checks against the env, the "discard" baseline, state normalisation and IQL's reward scaling.
// Time-limit cuts are dropped by ReplayBuffer(Transitions) itself, as D4RL's qlearning_dataset does.

#include <string>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/transitions.h"
#include "corimp/rl/state_normalizer.h"

namespace corimp {

/// \brief Choices made when preparing a dataset; defaults are TD3+BC's.
struct OfflineDataOptions {
  /// Drop every row with a missing action entry (the "discard" baseline). Off by default: the mask is
  /// ignored and the actions are trained on as stored, which for a repaired file are the imputations.
  bool drop_incomplete_actions = false;
  bool normalize_states = true;  ///< (s - mean) / (std + 1e-3) on states and next states (TD3+BC, CORL)
  /// r * 1000 / (max - min episode return), the IQL paper's locomotion reward normalisation
  bool scale_rewards = false;
};

/// \brief A prepared dataset and what was done to it.
struct OfflineData {
  Transitions transitions;     ///< rows to train on, states normalised, rewards scaled
  StateNormalizer normalizer;  ///< empty when states are not normalised; evaluation applies it
  float reward_scale = 1.0f;
  Eigen::Index rows_read = 0;
  Eigen::Index rows_incomplete_dropped = 0;  ///< rows dropped for a missing action
  Eigen::Index rows_unknown_next = 0;        ///< derived next state unknown (the last row), dropped
};

/// Checks `data` (read from `source`) against an env with these dims and prepares it. Throws Error
/// naming `source` if it is empty, its widths differ from the env's, it holds NaN/inf, nothing is
/// left after dropping, or rewards cannot be scaled (every episode has the same return).
OfflineData prepareOfflineData(const Transitions& data, const DatasetReadReport& report, const std::string& source,
                               const std::string& envName, int observationDim, int actionDim,
                               const OfflineDataOptions& options);

/// 1000 / (max - min) over the returns of the episodes of `data` (split at terminals and timeouts;
/// a trailing unfinished episode counts only if no episode finished), as IQL's train_offline.py.
float episodeReturnRewardScale(const Transitions& data, const std::string& source);

}  // namespace corimp
