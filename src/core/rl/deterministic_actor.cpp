#include "corimp/rl/deterministic_actor.h"

#include <sstream>
#include <string>

#include "corimp/data/error.h"

namespace corimp {
namespace {

nn::Mlp tanhMlp(int observationDim, int actionDim, const std::vector<int>& hiddenSizes, std::uint64_t seed) {
  nn::Mlp net(observationDim, seed);
  for (const int width : hiddenSizes) net.linear(width).relu();
  net.linear(actionDim).tanh();
  return net;
}

std::string joined(const std::vector<int>& sizes) {
  std::string text;
  for (const int size : sizes) text += (text.empty() ? "" : ",") + std::to_string(size);
  return text;
}

std::vector<int> parseSizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) sizes.push_back(std::stoi(item));
  return sizes;
}

}  // namespace

DeterministicActor::DeterministicActor(int observationDim, int actionDim, const std::vector<int>& hiddenSizes,
                                       std::uint64_t seed)
    : hiddenSizes_(hiddenSizes),
      network_(tanhMlp(observationDim, actionDim, hiddenSizes, seed)),
      row_(1, observationDim),
      action_(actionDim) {}

std::unique_ptr<DeterministicActor> DeterministicActor::fromState(const ModelState& state) {
  auto actor = std::make_unique<DeterministicActor>(std::stoi(state.attribute("observation_dim")),
                                                    std::stoi(state.attribute("action_dim")),
                                                    parseSizes(state.attribute("hidden_sizes")), 0);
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
  state.attributes["hidden_sizes"] = joined(hiddenSizes_);
  state.attributes["observation_dim"] = std::to_string(observationDim());
  state.attributes["action_dim"] = std::to_string(actionDim());
}

}  // namespace corimp
