#pragma once
// Minari datasets (Farama's successor to D4RL; what d3rlpy and TorchRL load), written and read as Minari 0.5
// does: <root>/<dataset_id>/data/ holds main_data.hdf5, one group `episode_{i}` per episode, and metadata.json.
// Followed: Farama-Foundation/Minari 0.5 — minari/dataset/minari_storage.py (MinariStorage.read/new,
// metadata.json), minari/dataset/_storages/hdf5_storage.py (get_episodes, _decode_infos),
// minari/dataset/minari_dataset.py (dataset_id, minari_version in supported_dataset_versions),
// minari/serialization.py (Box spaces), minari/data_collector/data_collector.py (infos: one per observation,
// the reset's first), minari/storage/datasets_root_dir.py (<root>/<namespace>/<name>-v<N>).
//
// An episode of T steps holds `observations` (T+1 rows: every state, the last one's too), `actions`,
// `rewards`, `terminations`, `truncations` (T rows; from and to our terminals and timeouts), and in
// `infos/` our `action_mask` and `action_std` aligned as Minari aligns infos: row t+1 is step t's (row 0
// belongs to the reset, which commands nothing: mask 1, std 0). D4RL's `infos/qpos` / `infos/qvel` hold the
// state *before* each step, one row short of Minari's alignment (the final state's qpos is not in a D4RL
// file), so they go to `d4rl_infos/` (T rows), which Minari's reader leaves alone. metadata.json carries
// our metadata attributes as `corimp_metadata`, so ours -> Minari -> ours gives back the same file.

#include <optional>
#include <string>
#include <vector>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/transitions.h"

namespace corimp {

/// The Minari version our metadata.json names: in the supported_dataset_versions of every Minari 0.5.x.
inline constexpr const char* kMinariVersion = "0.5.0";

/// \brief What metadata.json says beyond the arrays (minariInfoOf fills it for our datasets).
struct MinariInfo {
  std::string dataset_id;         ///< (namespace/)name-vN, as Minari's parse_dataset_id accepts
  std::vector<float> action_low;  ///< the action Box: one bound per dim, or empty = (-inf, inf)
  std::vector<float> action_high;
  std::optional<double> ref_min_score;  ///< D4RL's random and expert returns (minari.get_normalized_score)
  std::optional<double> ref_max_score;
  std::string env_spec;     ///< Gymnasium EnvSpec.to_json() of the env, or empty
  std::string description;  ///< how the data was made and repaired
};

/// The dataset directory of `dataset_id` under the Minari root `root` (root/namespace/name-vN). Throws
/// Error naming `dataset_id` unless it has the form (namespace/)name-vN.
std::string minariDatasetDir(const std::string& root, const std::string& dataset_id);

/// Writes `data` as the Minari dataset `info.dataset_id` under the root directory `root` (which must exist;
/// namespace directories are created) and returns its directory. The dataset is built in a hidden sibling
/// directory and renamed into place: a failed or killed run leaves no dataset. An existing dataset is an
/// Error (Minari never overwrites one either: delete it or raise the version).
std::string writeMinariDataset(const std::string& root, const Transitions& data, const MinariInfo& info);

/// Reads the Minari dataset in directory `path` (the dataset's directory or its data/) into our
/// transitions: next_observations from the T+1 observations, terminals from terminations, timeouts from
/// truncations, the mask from infos/action_mask (else `missing_as` decides, as for a D4RL file). Throws Error
/// naming the file and what was expected for anything else (no metadata.json, a format other than hdf5,
/// non-Box spaces, an episode whose arrays disagree in length with each other or with total_steps).
Transitions readMinariDataset(const std::string& path, MissingAs missing_as = MissingAs::None,
                              DatasetReadReport* report = nullptr);

}  // namespace corimp
