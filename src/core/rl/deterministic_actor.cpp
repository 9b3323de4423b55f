#include "corimp/rl/deterministic_actor.h"

#include <string>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp {
namespace {

nn::Mlp tanhMlp(int observationDim, int actionDim, const std::vector<int>& hiddenSizes, std::uint64_t seed) {
  nn::Mlp net(observationDim, seed);
  for (const int width : hiddenSizes) net.linear(width).relu();
  net.linear(actionDim).tanh();
  return net;
}

}  // namespace

DeterministicActor::DeterministicActor(int observationDim, int actionDim, const std::vector<int>& hiddenSizes,
                                       std::uint64_t seed)
    : hiddenSizes_(hiddenSizes),
      network_(tanhMlp(observationDim, actionDim, hiddenSizes, seed)),
      row_(1, observationDim),
      action_(actionDim) {}

std::unique_ptr<DeterministicActor> DeterministicActor::fromState(const ModelState& state) {
  const std::vector<int> hiddenSizes = parseWidths(state.attribute("hidden_sizes"), "policy attribute hidden_sizes");
  auto actor = std::make_unique<DeterministicActor>(std::stoi(state.attribute("observation_dim")),
                                                    std::stoi(state.attribute("action_dim")), hiddenSizes, 0);
  actor->network_.loadParameters(state, "actor/");
  return actor;
}

const VectorF& DeterministicActor::act(const VectorF& observation, ActionMode) {
  if (observation.size() != row_.cols()) {
    throw Error("DeterministicActor::act: observation has " + std::to_string(observation.size()) +
                " entries, the actor takes " + std::to_string(row_.cols()));
  }
  row_.row(0) = observation.transpose();
  action_ = network_.forward(row_, nn::Mode::Eval).row(0).transpose();
  return action_;
}

void DeterministicActor::saveActor(ModelState& state) const {
  network_.saveParameters(state, "actor/");
  state.attributes["policy_class"] = "deterministic_tanh";
  state.attributes["hidden_sizes"] = joinedWidths(hiddenSizes_);
  state.attributes["observation_dim"] = std::to_string(observationDim());
  state.attributes["action_dim"] = std::to_string(actionDim());
}

}  // namespace corimp
