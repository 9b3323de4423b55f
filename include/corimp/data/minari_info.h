#pragma once
// What a Minari export of one of our datasets says about it, gathered from where each fact already lives:
// the action bounds of impute/action_bounds.h, D4RL's reference returns of metrics/d4rl_score.h, the
// Gymnasium task our env reproduces, and the metadata attributes that say how the data was made and repaired.

#include <string>

#include "corimp/data/minari_dataset.h"
#include "corimp/data/transitions.h"

namespace corimp {

/// The MinariInfo of `data` exported as `dataset_id`, its description naming `source` (the input file).
/// A dataset of halfcheetah / hopper / walker2d (metadata `env`) gets the Gymnasium v4 task's env_spec
/// (v4 is Gym v3's dynamics and rewards on the mujoco bindings: the -v2 D4RL datasets' env), ref scores
/// and the [-1, 1] action Box; any other gets the bounds its metadata gives, or none.
MinariInfo minariInfoOf(const Transitions& data, const std::string& dataset_id, const std::string& source);

}  // namespace corimp
