#pragma once
// Private to rl/: the network shape and optimiser set-up TD3+BC and IQL share.

#include <cstdint>
#include <vector>

#include "corimp/nn/adam.h"
#include "corimp/nn/mlp.h"

namespace corimp::offline {

/// Linear(in, h)-ReLU-Linear(h, h)-ReLU-Linear(h, out), PyTorch's default init from `seed`.
inline nn::Mlp twoHiddenLayers(int in, int hidden, int out, std::uint64_t seed) {
  nn::Mlp net(in, seed);
  net.linear(hidden).relu().linear(hidden).relu().linear(out);
  return net;
}

/// The parameters of `a` then those of `b`: one optimiser over two networks (twin critics).
inline std::vector<nn::Parameter*> concat(const std::vector<nn::Parameter*>& a, const std::vector<nn::Parameter*>& b) {
  std::vector<nn::Parameter*> all(a);
  all.insert(all.end(), b.begin(), b.end());
  return all;
}

/// torch.optim.Adam(lr = learningRate), the other settings PyTorch's defaults.
inline nn::AdamOptions adamWith(float learningRate) {
  nn::AdamOptions options;
  options.learning_rate = learningRate;
  return options;
}

}  // namespace corimp::offline
