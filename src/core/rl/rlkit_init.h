#pragma once
// Private to rl/: rlkit's weight initialisation (rlkit/torch/networks/mlp.py), which D4RL's SAC
// policies were trained from.

#include <cmath>
#include <random>

#include "corimp/nn/mlp.h"

namespace corimp::rlkit {

/// Hidden layers: weight U(±1/sqrt(out features)) (ptu.fanin_init takes size[0] of the out x in
/// weight), bias 0. If `hasOutputLayer`, the last layer instead gets weight and bias U(±outputBound)
/// (init_w: 3e-3 for Q networks, 1e-3 for the policy heads).
inline void initialize(nn::Mlp& net, bool hasOutputLayer, float outputBound, std::mt19937_64& rng) {
  const auto& parameters = net.parameters();
  for (std::size_t i = 0; i + 1 < parameters.size(); i += 2) {
    nn::Parameter& weight = *parameters[i];
    nn::Parameter& bias = *parameters[i + 1];
    const bool output = hasOutputLayer && i + 2 == parameters.size();
    const float bound = output ? outputBound : 1.0f / std::sqrt(static_cast<float>(weight.value.rows()));
    std::uniform_real_distribution<float> uniform(-bound, bound);
    for (Eigen::Index k = 0; k < weight.value.size(); ++k) weight.value.data()[k] = uniform(rng);
    for (Eigen::Index k = 0; k < bias.value.size(); ++k) bias.value.data()[k] = output ? uniform(rng) : 0.0f;
  }
}

}  // namespace corimp::rlkit
