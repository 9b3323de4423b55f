// Writing a Minari dataset: the layout Minari 0.5's HDF5Storage.update_episodes and MinariStorage.new
// produce (see corimp/data/minari_dataset.h for the files followed).
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/data/minari_dataset.h"
#include "hdf5_util.h"
#include "minari_spaces.h"

namespace corimp {

namespace fs = std::filesystem;

std::string minariDatasetDir(const std::string& root, const std::string& dataset_id) {
  // minari/dataset/minari_dataset.py: DATASET_ID_RE, with the version required (parse_dataset_id int()s it).
  static const std::regex id_re(R"(^(?:([-_\w][-_\w/]*[-_\w]+)/)?([-_\w]+?)-v(\d+)$)");
  if (!std::regex_match(dataset_id, id_re))
    throw Error("dataset id '" + dataset_id + "': expected (namespace/)name-vN, e.g. corimp/hopper/medium-v0");
  return (fs::path(root) / dataset_id).string();
}

namespace {

/// The last row of every episode: a terminal, a timeout, the file's last row, or a row whose next state is
/// not the next row's state (D4RL files put episodes end to end; only then is the T+1-th observation known).
std::vector<Eigen::Index> episodeEnds(const Transitions& data) {
  std::vector<Eigen::Index> ends;
  const Eigen::Index n = data.rows();
  const std::size_t row_bytes = static_cast<std::size_t>(data.stateDim()) * sizeof(float);
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool last =
        i + 1 == n || data.terminals[i] || data.timeouts[i] ||
        std::memcmp(data.next_observations.row(i).data(), data.observations.row(i + 1).data(), row_bytes) != 0;
    if (last) ends.push_back(i);
  }
  return ends;
}

/// A hidden sibling directory that becomes the dataset on commit() and is removed otherwise. Hidden, so that
/// Minari's list_local_datasets skips it while it is written (it lists non-hidden directories only).
class StagingDir {
 public:
  explicit StagingDir(const fs::path& target) : target_(target) {
    const std::string prefix = "." + target.filename().string() + ".tmp-";
    std::error_code ec;
    for (const fs::directory_entry& entry : fs::directory_iterator(target.parent_path(), ec)) {
      const std::string name = entry.path().filename().string();
      if (name.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string pid = name.substr(prefix.size());
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
      const pid_t owner = static_cast<pid_t>(std::stol(pid));  // a killed writer's leftovers
      if (owner != ::getpid() && ::kill(owner, 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
    }
    path_ = target.parent_path() / (prefix + std::to_string(::getpid()));
    fs::remove_all(path_, ec);
    fs::create_directories(path_ / "data", ec);
    if (ec) throw Error(target_.string() + ": cannot create " + path_.string() + ": " + ec.message());
  }
  ~StagingDir() {
    std::error_code ec;
    if (!committed_) fs::remove_all(path_, ec);
  }
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const fs::path& path() const { return path_; }
  void commit() {
    std::error_code ec;
    fs::rename(path_, target_, ec);
    if (ec) throw Error(target_.string() + ": cannot rename " + path_.string() + " onto it: " + ec.message());
    committed_ = true;
  }

 private:
  fs::path target_;
  fs::path path_;
  bool committed_ = false;
};

void writeEpisode(H5::H5File& file, const Transitions& data, Eigen::Index begin, Eigen::Index end, long long id,
                  bool keep_imputed) {
  const std::string group_key = "episode_" + std::to_string(id);
  const Eigen::Index steps = end - begin;
  const hsize_t t = static_cast<hsize_t>(steps);
  const hsize_t s = static_cast<hsize_t>(data.stateDim()), a = static_cast<hsize_t>(data.actionDim());
  const H5::PredType& f32 = H5::PredType::IEEE_F32LE;
  const H5::PredType& native = H5::PredType::NATIVE_FLOAT;
  H5::Group group = hdf5::createGroup(file, group_key);
  hdf5::writeInt64Attribute(group, "id", id);
  hdf5::writeInt64Attribute(group, "total_steps", steps);
  const std::string at = group_key + "/";

  MatrixF observations(steps + 1, data.stateDim());
  observations.topRows(steps) = data.observations.middleRows(begin, steps);
  observations.row(steps) = data.next_observations.row(end - 1);
  hdf5::writeArray(file, at + "observations", observations.data(), {t + 1, s}, f32, native);
  MatrixF actions = data.actions.middleRows(begin, steps);
  const ActionMask mask = data.action_mask.middleRows(begin, steps);
  if (!keep_imputed) actions = (mask.array() == 0).select(0.0f, actions);  // the mask is the truth
  hdf5::writeArray(file, at + "actions", actions.data(), {t, a}, f32, native);
  hdf5::writeArray(file, at + "rewards", data.rewards.data() + begin, {t}, f32, native);
  hdf5::writeArray(file, at + "terminations", data.terminals.data() + begin, {t}, hdf5::boolType(), hdf5::boolType());
  hdf5::writeArray(file, at + "truncations", data.timeouts.data() + begin, {t}, hdf5::boolType(), hdf5::boolType());

  hdf5::createGroup(file, at + "infos");
  ActionMask info_mask(steps + 1, data.actionDim());
  info_mask.row(0).setOnes();
  info_mask.bottomRows(steps) = mask;
  hdf5::writeArray(file, at + "infos/action_mask", info_mask.data(), {t + 1, a}, H5::PredType::STD_U8LE,
                   H5::PredType::NATIVE_UINT8);
  if (data.action_std.size() > 0) {
    MatrixF info_std(steps + 1, data.actionDim());
    info_std.row(0).setZero();
    info_std.bottomRows(steps) = (mask.array() != 0).select(0.0f, data.action_std.middleRows(begin, steps));
    hdf5::writeArray(file, at + "infos/action_std", info_std.data(), {t + 1, a}, f32, native);
  }
  if (data.qpos.size() > 0 || data.qvel.size() > 0) hdf5::createGroup(file, at + "d4rl_infos");
  if (data.qpos.size() > 0)
    hdf5::writeArray(file, at + "d4rl_infos/qpos", data.qpos.row(begin).data(),
                     {t, static_cast<hsize_t>(data.qpos.cols())}, f32, native);
  if (data.qvel.size() > 0)
    hdf5::writeArray(file, at + "d4rl_infos/qvel", data.qvel.row(begin).data(),
                     {t, static_cast<hsize_t>(data.qvel.cols())}, f32, native);
}

std::string metadataJson(const Transitions& data, const MinariInfo& info, std::size_t episodes) {
  nlohmann::ordered_json json;
  json["dataset_id"] = info.dataset_id;
  json["total_episodes"] = episodes;
  json["total_steps"] = data.rows();
  json["data_format"] = "hdf5";
  json["observation_space"] = minari::serializeBox(static_cast<std::size_t>(data.stateDim()), {}, {});
  json["action_space"] =
      minari::serializeBox(static_cast<std::size_t>(data.actionDim()), info.action_low, info.action_high);
  if (!info.env_spec.empty()) json["env_spec"] = info.env_spec;
  json["minari_version"] = kMinariVersion;
  if (info.ref_min_score && info.ref_max_score) {
    json["ref_min_score"] = *info.ref_min_score;
    json["ref_max_score"] = *info.ref_max_score;
  }
  if (!info.description.empty()) json["description"] = info.description;
  json["algorithm_name"] = data.metadata.count("algorithm") ? data.metadata.at("algorithm") : "corimp";
  json["corimp_metadata"] = data.metadata;
  return json.dump(2) + "\n";
}

}  // namespace

std::string writeMinariDataset(const std::string& root, const Transitions& data, const MinariInfo& info) {
  const fs::path target = minariDatasetDir(root, info.dataset_id);
  if (!fs::is_directory(root)) throw Error(root + ": Minari root directory does not exist");
  if (fs::exists(target))
    throw Error(target.string() + ": a Minari dataset already exists there; delete it or raise the version");
  data.validate(info.dataset_id);
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (ec) throw Error(target.parent_path().string() + ": cannot create directory: " + ec.message());

  StagingDir staging(target);
  const std::vector<Eigen::Index> ends = episodeEnds(data);
  const std::string hdf5_path = (staging.path() / "data" / "main_data.hdf5").string();
  hdf5::quietErrors();
  H5::H5File file;
  try {
    file = H5::H5File(hdf5_path, H5F_ACC_TRUNC);
    Eigen::Index begin = 0;
    for (std::size_t e = 0; e < ends.size(); ++e) {
      writeEpisode(file, data, begin, ends[e] + 1, static_cast<long long>(e), holdsImputedValues(data.metadata));
      begin = ends[e] + 1;
    }
    file.close();  // complete on disk before metadata.json, the file Minari looks for first, appears
  } catch (const H5::Exception& e) {
    hdf5::abandon(file);
    throw Error(hdf5_path + ": cannot write Minari episodes (" + e.getDetailMsg() + ")");
  }
  writeFileAtomically((staging.path() / "data" / "metadata.json").string(), metadataJson(data, info, ends.size()));
  staging.commit();
  return target.string();
}

}  // namespace corimp
