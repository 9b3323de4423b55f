// Reading a Minari dataset as Minari 0.5's MinariStorage.read and HDF5Storage.get_episodes do (see
// corimp/data/minari_dataset.h), then splitting its episodes into our transitions.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "action_mask_rules.h"
#include "corimp/data/error.h"
#include "corimp/data/minari_dataset.h"
#include "corimp/data/read_watchdog.h"
#include "hdf5_util.h"
#include "minari_spaces.h"

namespace corimp {

namespace fs = std::filesystem;

namespace {

/// Minari keeps metadata.json and main_data.hdf5 in the dataset's data/ directory; either may be named.
fs::path dataDirectory(const fs::path& path) {
  if (fs::exists(path / "data" / "metadata.json")) return path / "data";
  if (fs::exists(path / "metadata.json")) return path;
  throw Error(path.string() +
              ": is a directory without data/metadata.json, expected a D4RL HDF5 file or a Minari dataset directory");
}

nlohmann::json readMetadata(const fs::path& file) {
  std::ifstream stream(file);
  if (!stream) throw Error(file.string() + ": cannot read");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(stream);
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": not JSON (" + e.what() + ")");
  }
  if (!json.is_object()) throw Error(file.string() + ": expected a JSON object");
  const auto require = [&](const char* key, bool ok, const char* expected) {
    if (!json.contains(key) || !ok) throw Error(file.string() + ": '" + key + "' missing or not " + expected);
  };
  require("dataset_id", json.contains("dataset_id") && json["dataset_id"].is_string(), "a string");
  require("total_episodes", json.contains("total_episodes") && json["total_episodes"].is_number_unsigned(), "a count");
  require("total_steps", json.contains("total_steps") && json["total_steps"].is_number_unsigned(), "a count");
  // MinariStorage.read would rebuild a missing space from env_spec with gym.make; corimp has no Gymnasium.
  require("observation_space", json.contains("observation_space") && json["observation_space"].is_string(),
          "a serialised space (corimp cannot rebuild it from env_spec)");
  require("action_space", json.contains("action_space") && json["action_space"].is_string(),
          "a serialised space (corimp cannot rebuild it from env_spec)");
  const std::string format = json.value("data_format", "");
  if (format != "hdf5")
    throw Error(file.string() + ": data_format '" + format + "', expected hdf5 (Minari's arrow storage is not read)");
  return json;
}

/// Metadata of a dataset we did not write: where it came from, and our env name when its env_spec is one of
/// our envs' Gymnasium tasks (so that scores are D4RL-normalised).
Metadata foreignMetadata(const nlohmann::json& json) {
  Metadata metadata{{"minari_dataset_id", json["dataset_id"].get<std::string>()}};
  if (json.contains("env_spec") && json["env_spec"].is_string()) {
    const std::string spec = json["env_spec"].get<std::string>();
    for (const auto& [gym_id, env] : {std::pair{"\"HalfCheetah-v", "halfcheetah"}, std::pair{"\"Hopper-v", "hopper"},
                                      std::pair{"\"Walker2d-v", "walker2d"}})
      if (spec.find(std::string("\"id\": ") + gym_id) != std::string::npos) metadata["env"] = env;
  }
  return metadata;
}

/// One episode's arrays, checked against each other and its total_steps.
struct Episode {
  MatrixF observations, actions, action_std, qpos, qvel;
  VectorF rewards;
  FlagVector terminations, truncations;
  ActionMask action_mask;
  bool has_mask = false;
};

Episode readEpisode(const H5::H5File& file, long long id, const std::string& source) {
  const std::string key = "episode_" + std::to_string(id);
  const std::string where = source + ": " + key;
  if (!hdf5::exists(file, key)) throw Error(where + " is missing (metadata.json counts it in total_episodes)");
  const H5::Group group = file.openGroup(key);
  const long long steps = hdf5::readInt64Attribute(group, "total_steps", where);
  Episode episode;
  const auto table = [&](const std::string& name) {
    if (hdf5::shape(file, key + "/" + name, source).size() != 2)
      throw Error(where + ": '" + name + "' must be 2-D (rows x dim)");
    return hdf5::readFloatMatrix(file, key + "/" + name, source);
  };
  const auto rows = [&](const std::string& name, Eigen::Index got, long long expected) {
    if (got != expected)
      throw Error(where + ": '" + name + "' has " + std::to_string(got) + " rows, expected " +
                  std::to_string(expected) + " (total_steps " + std::to_string(steps) + ")");
  };
  episode.observations = table("observations");
  rows("observations", episode.observations.rows(), steps + 1);
  episode.actions = table("actions");
  rows("actions", episode.actions.rows(), steps);
  const MatrixF rewards = hdf5::readFloatMatrix(file, key + "/rewards", source);
  if (rewards.cols() != 1) throw Error(where + ": 'rewards' must have shape (T,)");
  episode.rewards = rewards.col(0);
  rows("rewards", episode.rewards.rows(), steps);
  episode.terminations = hdf5::readFlags(file, key + "/terminations", source);
  rows("terminations", episode.terminations.rows(), steps);
  episode.truncations = hdf5::readFlags(file, key + "/truncations", source);
  rows("truncations", episode.truncations.rows(), steps);
  episode.has_mask = hdf5::exists(file, key + "/infos/action_mask");
  if (episode.has_mask) {
    episode.action_mask = hdf5::readMask(file, key + "/infos/action_mask", source);
    rows("infos/action_mask", episode.action_mask.rows(), steps + 1);
  }
  if (hdf5::exists(file, key + "/infos/action_std")) {
    episode.action_std = table("infos/action_std");
    rows("infos/action_std", episode.action_std.rows(), steps + 1);
  }
  if (hdf5::exists(file, key + "/d4rl_infos/qpos")) {
    episode.qpos = table("d4rl_infos/qpos");
    rows("d4rl_infos/qpos", episode.qpos.rows(), steps);
  }
  if (hdf5::exists(file, key + "/d4rl_infos/qvel")) {
    episode.qvel = table("d4rl_infos/qvel");
    rows("d4rl_infos/qvel", episode.qvel.rows(), steps);
  }
  return episode;
}

/// Every episode must carry the same optional columns with the same widths as the first.
void requireSameLayout(const Episode& first, const Episode& episode, long long id, const std::string& source) {
  const auto same = [&](const char* name, Eigen::Index a, Eigen::Index b) {
    if (a != b)
      throw Error(source + ": episode_" + std::to_string(id) + ": '" + name + "' has width " + std::to_string(b) +
                  ", episode_0 has " + std::to_string(a));
  };
  same("observations", first.observations.cols(), episode.observations.cols());
  same("actions", first.actions.cols(), episode.actions.cols());
  same("infos/action_mask", first.has_mask ? first.actions.cols() : 0,
       episode.has_mask ? episode.action_mask.cols() : 0);
  same("infos/action_std", first.action_std.cols(), episode.action_std.cols());
  same("d4rl_infos/qpos", first.qpos.cols(), episode.qpos.cols());
  same("d4rl_infos/qvel", first.qvel.cols(), episode.qvel.cols());
}

}  // namespace

Transitions readMinariDataset(const std::string& path, MissingAs missing_as, DatasetReadReport* report) {
  const fs::path data_dir = dataDirectory(path);
  const nlohmann::json json = readMetadata(data_dir / "metadata.json");
  const std::string source = (data_dir / "main_data.hdf5").string();
  const ReadWatchdog watchdog(source);  // see readDataset
  const H5::H5File file = hdf5::openForReading(source);
  const long long episodes = json["total_episodes"].get<long long>();
  const long long total_steps = json["total_steps"].get<long long>();
  const std::size_t state_dim =
      minari::boxSize(json["observation_space"].get<std::string>(), source, "observation_space");
  const std::size_t action_dim = minari::boxSize(json["action_space"].get<std::string>(), source, "action_space");

  Transitions data;
  bool had_mask = false;
  try {
    std::vector<Episode> read;
    long long steps = 0;
    for (long long id = 0; id < episodes; ++id) {
      read.push_back(readEpisode(file, id, source));
      requireSameLayout(read.front(), read.back(), id, source);
      steps += read.back().actions.rows();
    }
    if (steps != total_steps)
      throw Error(source + ": its episodes hold " + std::to_string(steps) + " steps, metadata.json says total_steps " +
                  std::to_string(total_steps));
    const Episode none;
    const Episode& first = read.empty() ? none : read.front();
    if (!read.empty() && (static_cast<std::size_t>(first.observations.cols()) != state_dim ||
                          static_cast<std::size_t>(first.actions.cols()) != action_dim))
      throw Error(source + ": episodes hold " + std::to_string(first.observations.cols()) + "-wide observations and " +
                  std::to_string(first.actions.cols()) + "-wide actions, the spaces say " + std::to_string(state_dim) +
                  " and " + std::to_string(action_dim));
    had_mask = first.has_mask;
    data = emptyTransitions(steps, {static_cast<Eigen::Index>(state_dim), static_cast<Eigen::Index>(action_dim),
                                    first.qpos.cols(), first.qvel.cols(), first.action_std.cols() > 0});
    data.action_mask = ActionMask::Ones(steps, static_cast<Eigen::Index>(action_dim));
    Eigen::Index at = 0;
    for (const Episode& episode : read) {
      const Eigen::Index t = episode.actions.rows();
      data.observations.middleRows(at, t) = episode.observations.topRows(t);
      data.next_observations.middleRows(at, t) = episode.observations.bottomRows(t);
      data.actions.middleRows(at, t) = episode.actions;
      data.rewards.segment(at, t) = episode.rewards;
      data.terminals.segment(at, t) = episode.terminations;
      data.timeouts.segment(at, t) = episode.truncations;
      // infos row 0 is the reset's; step k's are in row k + 1.
      if (had_mask) data.action_mask.middleRows(at, t) = episode.action_mask.bottomRows(t);
      if (episode.action_std.size() > 0) data.action_std.middleRows(at, t) = episode.action_std.bottomRows(t);
      if (episode.qpos.size() > 0) data.qpos.middleRows(at, t) = episode.qpos;
      if (episode.qvel.size() > 0) data.qvel.middleRows(at, t) = episode.qvel;
      at += t;
    }
  } catch (const H5::Exception& e) {
    throw Error(source + ": cannot read Minari episodes (" + e.getDetailMsg() + ")");
  }
  if (json.contains("corimp_metadata") && json["corimp_metadata"].is_object()) {
    for (const auto& [key, value] : json["corimp_metadata"].items())
      if (value.is_string()) data.metadata[key] = value.get<std::string>();
  } else {
    data.metadata = foreignMetadata(json);
  }
  settleActionMask(data, had_mask, missing_as, source);
  data.validate(source);
  if (report) *report = {had_mask, false, true};
  return data;
}

}  // namespace corimp
