#include "corimp/rl/policy_file.h"

#include <filesystem>

#include "corimp/data/error.h"
#include "corimp/rl/deterministic_actor.h"
#include "corimp/rl/normalizing_policy.h"
#include "corimp/rl/tanh_gaussian_actor.h"

namespace corimp {
namespace {

std::unique_ptr<Policy> rebuildActor(const ModelState& state, const std::string& policyClass) {
  if (policyClass == "tanh_gaussian") return TanhGaussianActor::fromState(state);
  if (policyClass == "deterministic_tanh") return DeterministicActor::fromState(state);
  throw Error("unknown policy_class '" + policyClass + "' (known: tanh_gaussian, deterministic_tanh)");
}

}  // namespace

void savePolicyFile(const std::string& path, const Policy& policy, const PolicyInfo& info) {
  ModelState state;
  policy.saveActor(state);
  info.normalizer.save(state);
  state.attributes["format"] = "corimp_policy";
  state.attributes["algorithm"] = info.algorithm;
  state.attributes["env"] = info.env;
  state.attributes["training_step"] = std::to_string(info.training_step);
  state.attributes["source"] = info.source;
  for (const auto& [key, value] : info.notes) state.attributes["note/" + key] = value;
  writeModelFile(path, state);
}

LoadedPolicy loadPolicyFile(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": policy file not found");
  const ModelState state = readModelFile(path);
  if (state.attributes.count("policy_class") == 0) {
    throw Error(path + ": not a policy file (no 'policy_class' attribute)");
  }
  LoadedPolicy loaded;
  PolicyInfo& info = loaded.info;
  try {
    info.policy_class = state.attribute("policy_class");
    info.observation_dim = std::stoi(state.attribute("observation_dim"));
    info.action_dim = std::stoi(state.attribute("action_dim"));
    info.hidden_sizes = state.attributeOr("hidden_sizes", "");
    info.algorithm = state.attributeOr("algorithm", "");
    info.env = state.attributeOr("env", "");
    info.source = state.attributeOr("source", "");
    info.training_step = std::stoll(state.attributeOr("training_step", "0"));
    info.normalizer = StateNormalizer::load(state);
    for (const auto& [key, value] : state.attributes) {
      if (key.compare(0, 5, "note/") == 0) info.notes[key.substr(5)] = value;
    }
    loaded.policy = rebuildActor(state, info.policy_class);
  } catch (const std::exception& e) {
    throw Error(path + ": " + e.what());
  }
  if (!info.normalizer.empty()) {
    if (info.normalizer.mean.size() != info.observation_dim) {
      throw Error(path + ": state_mean has " + std::to_string(info.normalizer.mean.size()) + " entries, the actor " +
                  "takes " + std::to_string(info.observation_dim));
    }
    loaded.policy = std::make_unique<NormalizingPolicy>(std::move(loaded.policy), info.normalizer);
  }
  return loaded;
}

void checkPolicyFitsEnv(const LoadedPolicy& loaded, const std::string& path, const std::string& envName,
                        int observationDim, int actionDim) {
  const PolicyInfo& info = loaded.info;
  if (info.observation_dim != observationDim || info.action_dim != actionDim) {
    throw Error(path + ": policy takes observation dim " + std::to_string(info.observation_dim) + " and action dim " +
                std::to_string(info.action_dim) + ", env " + envName + " has " + std::to_string(observationDim) +
                " and " + std::to_string(actionDim));
  }
  if (!info.env.empty() && info.env != envName) {
    throw Error(path + ": policy was trained on '" + info.env + "', not '" + envName + "'");
  }
}

}  // namespace corimp
