#include "fuzz_targets.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "corimp/bag2/cdr_reader.h"
#include "corimp/bag2/ros2_messages.h"
#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/model_file.h"
#include "corimp/data/text.h"
#include "corimp/experiment/experiment_spec.h"
#include "corimp/experiment/plan.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/imputer_training.h"
#include "corimp/rl/agent_training.h"
#include "corimp/rl/policy_file.h"
#include "corimp/stream/converter_config.h"
#include "corimp/ros/bag_converter.h"
#include "corimp/sim/make_env.h"
#include "ros_params_target.h"

namespace corimp::fuzz {
namespace {

namespace fs = std::filesystem;

template <typename Matrix>
void requireFinite(const Matrix& values, const std::string& what) {
  if (!values.allFinite()) throw FuzzFailure("accepted, but " + what + " holds NaN or inf");
}

/// What every accepted dataset must be: finite where the data conventions say so, a 0/1 mask, and the
/// same arrays after a write and a read by our own writer (a file we accept is one we can reproduce).
void checkDataset(const Transitions& data, const std::string& scratch) {
  requireFinite(data.observations, "observations");
  requireFinite(data.next_observations, "next_observations");
  requireFinite(data.rewards, "rewards");
  requireFinite(data.actions, "actions");
  if (((data.action_mask.array() != 0) && (data.action_mask.array() != 1)).any())
    throw FuzzFailure("accepted, but action_mask holds a value other than 0 and 1");
  const std::string copy = scratch + "/copy.h5";
  writeDataset(copy, data);
  const Transitions back = readDataset(copy);
  if (back.observations != data.observations || back.actions != data.actions || back.rewards != data.rewards ||
      back.action_mask != data.action_mask || back.terminals != data.terminals || back.timeouts != data.timeouts)
    throw FuzzFailure("accepted, but a write and read of it changed the arrays");
  fs::remove(copy);
}

/// A small hopper-shaped dataset with every other row missing the dims `missing` (for the imputer models).
Transitions hopperRows(const std::vector<int>& missing = {1, 2}) {
  const int rows = 64, state_dim = 11, action_dim = 3;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  Transitions data;
  data.observations = MatrixF::NullaryExpr(rows, state_dim, [&] { return uniform(rng); });
  data.next_observations = MatrixF::NullaryExpr(rows, state_dim, [&] { return uniform(rng); });
  data.actions = MatrixF::NullaryExpr(rows, action_dim, [&] { return uniform(rng); });
  data.rewards = VectorF::Zero(rows);
  data.terminals = FlagVector::Zero(rows);
  data.timeouts = FlagVector::Zero(rows);
  data.action_mask = ActionMask::Ones(rows, action_dim);
  for (int i = 0; i < rows; i += 2)
    for (const int dim : missing) {
      data.action_mask(i, dim) = 0;
      data.actions(i, dim) = 0.0f;
    }
  return data;
}

void datasetTarget(const std::string& input, const std::string& scratch) {
  for (const MissingAs missing_as : {MissingAs::None, MissingAs::Nan}) {
    Transitions data;
    try {
      data = readDataset(input, missing_as);
    } catch (const Error&) {
      if (missing_as == MissingAs::None) continue;  // a NaN action may be legal with --missing-as nan
      throw;
    }
    checkDataset(data, scratch);
    return;
  }
}

void modelTarget(const std::string& input, const std::string&) {
  const ModelState state = readModelFile(input);
  const std::unique_ptr<Imputer> imputer = loadImputer(input);
  const auto kind = state.attributes.find("context");
  std::vector<int> missing;  // every dim the model may fill in
  const std::vector<Eigen::Index> required = imputer->requiredObservedDims();
  for (int dim = 0; dim < 3; ++dim)
    if (std::find(required.begin(), required.end(), dim) == required.end()) missing.push_back(dim);
  const Transitions data = hopperRows(missing);
  const MatrixF context = imputationContext(data, kind == state.attributes.end() ? "none" : kind->second);
  const MatrixF repaired = imputer->impute(data.actions, data.action_mask, context);
  requireFinite(repaired, "the repaired actions");
  if (repaired.rows() != data.actions.rows() || repaired.cols() != data.actions.cols())
    throw FuzzFailure("accepted, but the repair has another shape than its input");
}

void policyTarget(const std::string& input, const std::string&) {
  LoadedPolicy loaded = loadPolicyFile(input);
  checkPolicyFitsEnv(loaded, input, "hopper", 11, 3);
  const VectorF observation = VectorF::Constant(11, 0.5f);
  for (const ActionMode mode : {ActionMode::Deterministic, ActionMode::Stochastic}) {
    loaded.policy->seedNoise(1);
    requireFinite(loaded.policy->act(observation, mode), "the policy's action");
  }
}

void experimentTarget(const std::string& input, const std::string& scratch) {
  const experiment::ExperimentSpec spec = experiment::loadExperimentSpec(input, envActionDims());
  const experiment::Plan plan = experiment::makePlan(spec, scratch, {"/bin", "/scripts", "/policies"});
  if (plan.cells.empty()) throw FuzzFailure("accepted, but its plan has no cell");
  std::set<std::string> ids;
  for (const experiment::Step& step : plan.steps)
    if (!ids.insert(step.id).second) throw FuzzFailure("accepted, but its plan has step " + step.id + " twice");
}

void converterConfigTarget(const std::string& input, const std::string&) {
  const ConverterConfig config = loadConverterConfig(input);
  if (config.joints.empty()) throw FuzzFailure("accepted a converter config without joints");
}

/// The configuration the corpus bags were recorded for (test/fuzz/make_corpus.py writes them).
const char* kBagConfig = R"(
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]
rate: 20.0
interpolation: zoh
time_source: header
stale_after: 0.075
observations: {joint_states_topic: /joint_states}
actions: {source: float64, topic_pattern: "/sim/{joint}_effort_controller/command"}
)";

/// ... and for the group command bag: the efforts as one std_msgs/Float64MultiArray per step.
const char* kGroupBagConfig = R"(
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]
rate: 20.0
time_source: header
stale_after: 0.075
observations: {joint_states_topic: /joint_states}
actions: {source: float64_multi_array, array_topic: /effort_controller/command}
)";

void convertBag(const char* config, const std::string& input, const std::string& scratch) {
  const std::string output = scratch + "/converted.h5";
  BagConverter converter(parseConverterConfig(config, "fuzz bag config"), {input});
  converter.convert(output);
  checkDataset(readDataset(output), scratch);
}

void bagTarget(const std::string& input, const std::string& scratch) { convertBag(kBagConfig, input, scratch); }
void groupBagTarget(const std::string& input, const std::string& scratch) {
  convertBag(kGroupBagConfig, input, scratch);
}

/// A CDR payload decoded as each ROS 2 type the converter reads: accepted by some, the others reject it.
void cdrTarget(const std::string& input, const std::string&) {
  std::ifstream file(input, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const auto size = static_cast<std::uint32_t>(bytes.size());
  bool accepted = false;
  const auto attempt = [&](const auto& decode) {
    try {
      decode();
      accepted = true;
    } catch (const bag2::CdrError&) {
    }
  };
  bag2::Ros2JointState state;
  bag2::Ros2Float64MultiArray array;
  attempt([&] { bag2::decodeJointState(bytes.data(), size, state); });
  attempt([&] { bag2::decodeFloat64MultiArray(bytes.data(), size, array); });
  attempt([&] { bag2::decodeFloat64(bytes.data(), size); });
  attempt([&] { bag2::decodeBool(bytes.data(), size); });
  if (state.name.size() > size || array.data.size() > size)
    throw FuzzFailure("decoded more elements than the payload has bytes");
  if (!accepted) throw Error(input + ": no ROS 2 type decodes it");
}

/// The resume path of train_agent: the bytes as DIR/checkpoint.h5 of a run continued for a few steps on
/// a small hopper dataset. The algorithm is the one whose state the checkpoint holds.
void checkpointTarget(const std::string& input, const std::string& scratch) {
  const ModelState state = readModelFile(input);
  std::string algo = "td3bc";  // what train_agent --algo would say: SAC names itself, IQL's keys say iql/
  for (const auto& [key, value] : state.attributes)
    if (key.rfind("iql/", 0) == 0) algo = "iql";
  if (state.attributes.count("algorithm")) algo = state.attributes.at("algorithm");
  const std::string run = scratch + "/run", data = scratch + "/data.h5";
  fs::create_directories(run);
  fs::copy_file(input, run + "/checkpoint.h5");
  writeDataset(data, hopperRows());
  AgentTrainingSettings settings;
  settings.algo = algo;
  settings.data = data;
  settings.replay_size = 2000;
  settings.iql_scale_rewards = false;  // the dataset is one episode
  TrainingLoopConfig& loop = settings.loop;
  loop.total_steps = 60;  // the corpus checkpoints are at step 40
  if (algo == "iql") {    // its cosine schedule fixes the run's length
    const double planned = state.attributes.count("iql/max_steps") ? state.number("iql/max_steps") : 60.0;
    if (planned >= 1 && planned <= 1000) loop.total_steps = static_cast<std::int64_t>(planned);
  }
  loop.warmup_steps = 10;
  loop.eval_every = 30;
  loop.eval_episodes = 1;
  loop.checkpoint_every = 30;
  loop.out_dir = run;
  loop.env_name = "hopper";
  loop.resume = true;
  loop.progress_seconds = 1e9;
  const std::unique_ptr<MujocoEnv> eval_env = makeEnv("hopper"), train_env = makeEnv("hopper");
  try {
    AgentTraining training(settings, *eval_env, algo == "sac" ? train_env.get() : nullptr);
    const AgentTrainingResult result = training.run();
    if (!std::isfinite(result.summary.best_score) || !std::isfinite(result.summary.last_evaluation.mean_return))
      throw FuzzFailure("accepted, but the resumed run's scores are not finite");
    LoadedPolicy actor = loadPolicyFile(run + "/actor_final.h5");
    requireFinite(actor.policy->act(VectorF::Zero(11), ActionMode::Deterministic), "the resumed actor's action");
  } catch (const Error& e) {
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(run))
      if (entry.is_regular_file() && entry.path().filename() != "checkpoint.h5")
        throw FuzzFailure("rejected (" + std::string(e.what()) + "), but left " + entry.path().filename().string() +
                          " in the run folder");
    fs::remove_all(run);
    fs::remove(data);
    throw;
  }
  fs::remove_all(run);
  fs::remove(data);
}

}  // namespace

const std::vector<FuzzTarget>& fuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      {"dataset", ".h5", datasetTarget},
      {"model", ".h5", modelTarget},
      {"policy", ".h5", policyTarget},
      {"experiment_yaml", ".yaml", experimentTarget},
      {"converter_yaml", ".yaml", converterConfigTarget},
      {"bag", ".bag", bagTarget},
      {"group_bag", ".bag", groupBagTarget},  // Float64MultiArray group commands (GroupCommand, its length walk)
      {"mcap", ".mcap", bagTarget},  // ROS 2 bags: the same recordings as MCAP and sqlite3 files (make_corpus.py)
      {"db3", ".db3", bagTarget},
      {"cdr", ".cdr", cdrTarget},
      {"checkpoint", ".h5", checkpointTarget},
      {"ros_params", ".yaml", rosParamsTarget},
  };
  return targets;
}

const FuzzTarget& fuzzTarget(const std::string& name) {
  std::vector<std::string> names;
  for (const FuzzTarget& target : fuzzTargets()) {
    if (target.name == name) return target;
    names.push_back(target.name);
  }
  throw Error("no fuzz target '" + name + "' (targets: " + joined(names, ", ") + ")");
}

}  // namespace corimp::fuzz
