#pragma once
// Private to rl/: an agent's networks and optimisers in its checkpoint. Each agent lists its parts once
// (a state-file prefix with an nn::Mlp or an nn::Adam, in its forEach... functions), and save and load
// both walk that list with these visitors, so no part can be saved without being restored.

#include "corimp/data/model_file.h"
#include "corimp/nn/adam.h"
#include "corimp/nn/mlp.h"

namespace corimp::saved_parts {

/// Writes every visited part into `state` under its prefix.
struct Save {
  ModelState& state;
  void operator()(const char* prefix, const nn::Mlp& network) const { network.saveParameters(state, prefix); }
  void operator()(const char* prefix, const nn::Adam& optimizer) const { optimizer.saveState(state, prefix); }
};

/// Reads every visited part back from `state`; throws Error naming an absent or mis-shaped array.
struct Load {
  const ModelState& state;
  void operator()(const char* prefix, nn::Mlp& network) const { network.loadParameters(state, prefix); }
  void operator()(const char* prefix, nn::Adam& optimizer) const { optimizer.loadState(state, prefix); }
};

}  // namespace corimp::saved_parts
