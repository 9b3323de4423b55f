#include "corimp/data/minari_info.h"

#include <cmath>

#include "corimp/impute/action_bounds.h"
#include "corimp/metrics/d4rl_score.h"

namespace corimp {

namespace {

/// \brief A Gymnasium task as gymnasium/envs/__init__.py registers it.
struct GymTask {
  const char* env;
  const char* id;
  const char* entry_point;
  const char* reward_threshold;  ///< JSON text: a number or null
};

constexpr GymTask kTasks[] = {
    {"halfcheetah", "HalfCheetah-v4", "gymnasium.envs.mujoco.half_cheetah_v4:HalfCheetahEnv", "4800.0"},
    {"hopper", "Hopper-v4", "gymnasium.envs.mujoco.hopper_v4:HopperEnv", "3800.0"},
    {"walker2d", "Walker2d-v4", "gymnasium.envs.mujoco.walker2d_v4:Walker2dEnv", "null"},
};

/// EnvSpec.to_json() of Gymnasium 1.0 (json.dumps of the spec's fields, in their order), which
/// MinariDataset turns back into an EnvSpec with EnvSpec.from_json.
std::string envSpecJson(const GymTask& task) {
  return std::string("{\"id\": \"") + task.id + "\", \"entry_point\": \"" + task.entry_point +
         "\", \"reward_threshold\": " + task.reward_threshold +
         ", \"nondeterministic\": false, \"max_episode_steps\": 1000, \"order_enforce\": true, "
         "\"disable_env_checker\": false, \"kwargs\": {}, \"additional_wrappers\": [], \"vector_entry_point\": null}";
}

/// "Made by ...; dropped ...; repaired by ...": the metadata attributes in three parts, so that a Minari
/// user reads how the data came to be without knowing our attribute names.
std::string describe(const Metadata& metadata, const std::string& source) {
  const char* const kDropped[] = {"missing_spec", "corrupted_from"};
  const char* const kRepaired[] = {"imputed_by"};
  const auto in = [](const std::string& key, const auto& keys) {
    for (const char* k : keys)
      if (key == k) return true;
    return false;
  };
  std::string made, dropped, repaired;
  for (const auto& [key, value] : metadata) {
    std::string& part = in(key, kDropped) ? dropped : in(key, kRepaired) ? repaired : made;
    part += (part.empty() ? "" : ", ") + key + "=" + value;
  }
  std::string text = "Exported by corimp dataset_convert from " + source +
                     ". Made by: " + (made.empty() ? "(no metadata)" : made) + ".";
  text += dropped.empty() ? " No action channels dropped." : " Action channels dropped: " + dropped + ".";
  text += repaired.empty() ? " Not repaired." : " Repaired (masked entries hold estimates): " + repaired + ".";
  return text +
         " infos/action_mask: 1 = observed, 0 = dropped (row t+1 is step t's); infos/action_std, where "
         "present: the repair's standard deviation.";
}

}  // namespace

MinariInfo minariInfoOf(const Transitions& data, const std::string& dataset_id, const std::string& source) {
  MinariInfo info;
  info.dataset_id = dataset_id;
  const ActionBounds bounds = datasetActionBounds(data, NAN, NAN);
  info.action_low = bounds.low;
  info.action_high = bounds.high;
  const auto env = data.metadata.find("env");
  for (const GymTask& task : kTasks) {
    if (env == data.metadata.end() || env->second != task.env) continue;
    info.env_spec = envSpecJson(task);
    const D4rlReference reference = d4rlReference(task.env);
    info.ref_min_score = reference.random_return;
    info.ref_max_score = reference.expert_return;
  }
  info.description = describe(data.metadata, source);
  return info;
}

}  // namespace corimp
