#include "corimp/rl/agent_training.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <type_traits>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/json_file.h"
#include "corimp/data/text.h"

namespace corimp {
namespace {

// Mean of the last five evaluations in the run's curve (which a resumed run extends), the number
// TD3+BC and IQL report; the normalised score for D4RL tasks, the return otherwise.
nlohmann::json finalScore(const std::string& curvePath) {
  std::ifstream csv(curvePath);
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> columns;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) columns.push_back(name);
  auto index = [&](const std::string& name) {
    const auto found = std::find(columns.begin(), columns.end(), name);
    if (found == columns.end()) throw Error(curvePath + ": no column '" + name + "'");
    return static_cast<std::size_t>(found - columns.begin());
  };
  const std::size_t normalized = index("eval_normalized_mean"), raw = index("eval_return_mean");
  std::vector<double> scores;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    const double value = std::stod(cells.at(normalized));
    scores.push_back(std::isnan(value) ? std::stod(cells.at(raw)) : value);
  }
  if (scores.empty()) throw Error(curvePath + ": no evaluations");
  const std::vector<double> lastFive(scores.end() - std::min<std::ptrdiff_t>(5, scores.size()), scores.end());
  double sum = 0.0;
  for (const double score : lastFive) sum += score;
  return {{"final_score", sum / static_cast<double>(lastFive.size())},
          {"last_scores", lastFive},
          {"evaluations", scores.size()}};
}

}  // namespace

const std::vector<std::string>& agentAlgorithms() {
  static const std::vector<std::string> names = {"sac", "td3bc", "iql"};
  return names;
}

bool agentOptionAppliesTo(const AgentTrainingOption& option, const std::string& algo) {
  const std::string group = option.group;
  if (group.empty()) return true;
  if (group == "online") return algo == "sac";
  if (group == "offline") return algo != "sac";
  return group == algo;
}

std::optional<SettingBreak> brokenAgentRule(const AgentTrainingSettings& settings) {
  return firstBrokenRule(
      settings, [](AgentTrainingSettings& values, auto&& visit) { forEachAgentTrainingOption(values, visit); });
}

void checkAgentTrainingSettings(const AgentTrainingSettings& settings) {
  if (const std::optional<SettingBreak> broken = brokenAgentRule(settings)) throw Error(broken->line());
}

std::vector<std::string> agentFlags(const AgentTrainingSettings& settings) {
  using Flag = AgentTrainingOption::Flag;
  AgentTrainingSettings tool, wanted = settings;
  std::vector<std::string> defaults, argv;
  forEachAgentTrainingOption(tool,
                             [&](const AgentTrainingOption&, auto& field) { defaults.push_back(settingText(field)); });
  std::size_t k = 0;
  forEachAgentTrainingOption(wanted, [&](const AgentTrainingOption& option, auto& field) {
    const std::string& fallback = defaults[k++];
    if (option.kind == Flag::None || !agentOptionAppliesTo(option, settings.algo)) return;
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, bool>) {
      if (field == (option.kind != Flag::Negated)) argv.push_back(option.flag);  // train_agent's bare flags
    } else {
      const std::string text = settingText(field);
      if (std::string(option.group).empty() || text != fallback) argv.insert(argv.end(), {option.flag, text});
    }
  });
  return argv;
}

AgentTraining::AgentTraining(AgentTrainingSettings settings, Env& evalEnv, Env* trainEnv)
    : settings_(std::move(settings)), evalEnv_(evalEnv), trainEnv_(trainEnv) {
  const std::string& algo = settings_.algo;
  const std::vector<std::string>& names = agentAlgorithms();
  if (std::find(names.begin(), names.end(), algo) == names.end())
    throw Error("algorithm '" + algo + "': expected sac, td3bc or iql");
  checkAgentTrainingSettings(settings_);
  TrainingLoopConfig& loop = settings_.loop;
  loop.batch_size = algo == "sac"     ? settings_.sac.batch_size
                    : algo == "td3bc" ? settings_.td3bc_batch
                                      : settings_.iql_batch;
  checkTrainingLoopConfig(loop);
  const int observationDim = evalEnv_.observationDim(), actionDim = evalEnv_.actionDim();
  if (algo == "sac") {
    if (trainEnv_ == nullptr) throw Error("sac trains online: it needs an env to train in");
    if (settings_.replay_size < loop.batch_size)
      throw Error("replay_size (" + std::to_string(settings_.replay_size) + ") must be at least the batch size (" +
                  std::to_string(loop.batch_size) + ")");
    agent_ = std::make_unique<Sac>(observationDim, actionDim, settings_.sac, loop.seed);
    buffer_ = std::make_unique<ReplayBuffer>(settings_.replay_size, observationDim, actionDim, loop.seed + 3);
    return;
  }
  if (settings_.data.empty()) throw Error(algo + " trains offline: no dataset given");
  if (!evalEnv_.actionLow().isConstant(-1.0f) || !evalEnv_.actionHigh().isConstant(1.0f))
    throw Error("env " + loop.env_name + ": TD3+BC and IQL here expect actions in [-1, 1]");
  const Transitions raw = readDataset(settings_.data, parseMissingAs(settings_.missing_as), &report_);
  OfflineDataOptions options;
  options.drop_incomplete_actions = settings_.drop_incomplete_actions;
  options.normalize_states = settings_.normalize_states;
  options.scale_rewards = algo == "iql" && settings_.iql_scale_rewards;
  prepared_ = prepareOfflineData(raw, report_, settings_.data, loop.env_name, observationDim, actionDim, options);
  buffer_ = std::make_unique<ReplayBuffer>(prepared_.transitions, loop.seed + 3, settings_.data);
  if (algo == "td3bc") {
    agent_ = std::make_unique<Td3Bc>(observationDim, actionDim, settings_.td3bc_batch, settings_.td3bc, loop.seed,
                                     prepared_.normalizer);
  } else {
    settings_.iql.max_steps = loop.total_steps;  // the actor's cosine schedule spans the whole run
    agent_ = std::make_unique<Iql>(observationDim, actionDim, settings_.iql_batch, settings_.iql, loop.seed,
                                   prepared_.normalizer);
  }
}

AgentTraining::~AgentTraining() = default;

std::string AgentTraining::description() const {
  char text[512];
  if (!offline()) {
    std::snprintf(text, sizeof text, "%s in %s online, replay buffer of %ld", settings_.algo.c_str(),
                  settings_.loop.env_name.c_str(), long(settings_.replay_size));
  } else {
    std::snprintf(text, sizeof text,
                  "%s: %ld rows, %ld transitions to train on (%ld dropped for a missing action), reward scale %g",
                  settings_.data.c_str(), long(prepared_.rows_read), long(buffer_->size()),
                  long(prepared_.rows_incomplete_dropped), prepared_.reward_scale);
  }
  return text;
}

AgentTrainingResult AgentTraining::run() {
  AgentTrainingResult result;
  const TrainingLoopConfig& loop = settings_.loop;
  result.summary = runTraining(*agent_, *buffer_, offline() ? nullptr : trainEnv_, evalEnv_, loop);
  if (!offline() || result.summary.stopped) return result;
  nlohmann::json json = finalScore(loop.out_dir + "/curve.csv");
  json.update({{"algorithm", settings_.algo},
               {"env", loop.env_name},
               {"data", settings_.data},
               {"seed", loop.seed},
               {"steps", result.summary.steps},
               {"best_score", result.summary.best_score},
               {"best_step", result.summary.best_step},
               {"wall_seconds", result.summary.wall_seconds},
               {"dataset",
                {{"rows_read", prepared_.rows_read},
                 {"transitions", buffer_->size()},
                 {"rows_incomplete_dropped", prepared_.rows_incomplete_dropped},
                 {"rows_unknown_next", prepared_.rows_unknown_next},
                 {"derived_next_observations", report_.derived_next_observations},
                 {"reward_scale", prepared_.reward_scale},
                 {"normalized_states", !prepared_.normalizer.empty()}}},
               {"command", loop.command}});
  writeJsonFile(loop.out_dir + "/summary.json", json);
  result.summary_json = std::move(json);
  return result;
}

}  // namespace corimp
