// train_agent --algo sac --env E --steps N --seed S --out DIR: trains an agent with the shared
// training loop (rl/training_loop.h). Each algorithm contributes its flags and its constructor below;
// the offline ones (td3bc, iql) train from --data FILE, any D4RL-format file including corrupted and
// repaired ones, and write DIR/summary.json with the final score (mean of the last five evaluations).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/rl/iql.h"
#include "corimp/rl/offline_dataset.h"
#include "corimp/rl/sac.h"
#include "corimp/rl/td3_bc.h"
#include "corimp/rl/training_loop.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

namespace {

std::vector<int> parseSizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) sizes.push_back(std::stoi(item));
  if (sizes.empty()) throw corimp::Error("--hidden: expected comma-separated layer widths, got '" + text + "'");
  return sizes;
}

/// SAC's flags (defaults: rlkit examples/sac.py) and its agent.
struct SacFlags {
  corimp::SacConfig config;
  std::string hidden = "256,256";
  void add(CLI::App& app) {
    auto* group = app.add_option_group("sac", "SAC (--algo sac) hyper-parameters");
    group->add_option("--sac-hidden", hidden, "hidden layer widths of policy and Q networks")->capture_default_str();
    group->add_option("--sac-policy-lr", config.policy_lr, "policy and alpha learning rate")->capture_default_str();
    group->add_option("--sac-qf-lr", config.qf_lr, "Q learning rate")->capture_default_str();
    group->add_option("--sac-discount", config.discount, "discount gamma")->capture_default_str();
    group->add_option("--sac-tau", config.soft_target_tau, "target Polyak rate")->capture_default_str();
    group->add_option("--sac-reward-scale", config.reward_scale, "reward scale")->capture_default_str();
  }
  std::unique_ptr<corimp::Agent> make(int observationDim, int actionDim, std::uint64_t seed) {
    config.hidden_sizes = parseSizes(hidden);
    return std::make_unique<corimp::Sac>(observationDim, actionDim, config, seed);
  }
};

/// TD3+BC's flags (defaults: the paper's, sfujim/TD3_BC) and its agent.
struct Td3BcFlags {
  corimp::Td3BcConfig config;
  int batch_size = 256;
  void add(CLI::App& app) {
    auto* group = app.add_option_group("td3bc", "TD3+BC (--algo td3bc) hyper-parameters");
    group->add_option("--td3bc-alpha", config.alpha, "weight of the RL term against behaviour cloning")
        ->capture_default_str();
    group->add_option("--td3bc-actor-lr", config.actor_lr, "actor learning rate")->capture_default_str();
    group->add_option("--td3bc-critic-lr", config.critic_lr, "critic learning rate")->capture_default_str();
    group->add_option("--td3bc-discount", config.discount, "discount gamma")->capture_default_str();
    group->add_option("--td3bc-tau", config.tau, "target Polyak rate")->capture_default_str();
    group->add_option("--td3bc-policy-noise", config.policy_noise, "target-policy noise std")->capture_default_str();
    group->add_option("--td3bc-noise-clip", config.noise_clip, "target-policy noise clip")->capture_default_str();
    group->add_option("--td3bc-policy-freq", config.policy_freq, "critic updates per actor update")
        ->capture_default_str();
    group->add_option("--td3bc-batch", batch_size, "minibatch size")->capture_default_str();
  }
  std::unique_ptr<corimp::Agent> make(int observationDim, int actionDim, std::uint64_t seed,
                                      const corimp::StateNormalizer& normalizer) {
    return std::make_unique<corimp::Td3Bc>(observationDim, actionDim, batch_size, config, seed, normalizer);
  }
};

/// IQL's flags (defaults: the paper's locomotion settings, CORL's iql.py) and its agent.
struct IqlFlags {
  corimp::IqlConfig config;
  int batch_size = 256;
  bool no_reward_scale = false;
  void add(CLI::App& app) {
    auto* group = app.add_option_group("iql", "IQL (--algo iql) hyper-parameters");
    group->add_option("--iql-expectile", config.expectile, "expectile tau of the V loss")->capture_default_str();
    group->add_option("--iql-beta", config.beta, "inverse temperature of the advantage weights")
        ->capture_default_str();
    group->add_option("--iql-actor-lr", config.actor_lr, "initial actor learning rate (cosine-decayed over --steps)")
        ->capture_default_str();
    group->add_option("--iql-critic-lr", config.critic_lr, "Q learning rate")->capture_default_str();
    group->add_option("--iql-value-lr", config.value_lr, "V learning rate")->capture_default_str();
    group->add_option("--iql-discount", config.discount, "discount gamma")->capture_default_str();
    group->add_option("--iql-tau", config.tau, "target Polyak rate")->capture_default_str();
    group->add_flag("--iql-deterministic", config.deterministic_actor,
                    "deterministic actor (CORL's hopper-medium setting) instead of the Gaussian one");
    group->add_flag("--iql-no-reward-scale", no_reward_scale,
                    "train on raw rewards instead of r * 1000 / (max - min episode return)");
    group->add_option("--iql-batch", batch_size, "minibatch size")->capture_default_str();
  }
  std::unique_ptr<corimp::Agent> make(int observationDim, int actionDim, std::uint64_t seed,
                                      const corimp::StateNormalizer& normalizer, std::int64_t totalSteps) {
    config.max_steps = totalSteps;  // the actor's cosine schedule spans the whole run
    return std::make_unique<corimp::Iql>(observationDim, actionDim, batch_size, config, seed, normalizer);
  }
};

/// The offline data flags (TD3+BC and IQL).
struct OfflineFlags {
  std::string data;
  std::string missing_as;
  bool drop_incomplete_actions = false;
  bool no_state_normalization = false;
  void add(CLI::App& app) {
    auto* group = app.add_option_group("offline", "offline algorithms (--algo td3bc | iql)");
    group->add_option("--data", data, "D4RL-format HDF5 dataset to train on");
    group->add_flag("--drop-incomplete-actions", drop_incomplete_actions,
                    "drop rows with any missing action (the 'discard' baseline); by default the mask is ignored "
                    "and the stored actions, imputed or not, are used");
    group->add_flag("--no-state-normalization", no_state_normalization,
                    "train on raw states instead of (s - mean) / (std + 1e-3)");
    corimp::tools::addMissingAsFlag(*group, missing_as);
  }
};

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
    if (found == columns.end()) throw corimp::Error(curvePath + ": no column '" + name + "'");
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
  if (scores.empty()) throw corimp::Error(curvePath + ": no evaluations");
  const std::vector<double> lastFive(scores.end() - std::min<std::ptrdiff_t>(5, scores.size()), scores.end());
  double sum = 0.0;
  for (const double score : lastFive) sum += score;
  return {{"final_score", sum / static_cast<double>(lastFive.size())}, {"last_scores", lastFive},
          {"evaluations", scores.size()}};
}

std::string commandLine(int argc, char** argv) {
  std::string text;
  for (int i = 0; i < argc; ++i) text += (i ? " " : "") + std::string(argv[i]);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Train an RL agent; writes the learning curve, checkpoints and actor snapshots to --out",
               "train_agent"};
  std::string algo, envName;
  corimp::TrainingLoopConfig loop;
  std::int64_t replaySize = 1000000;
  bool noReplayCheckpoint = false;
  app.add_option("--algo", algo, "algorithm: sac (online) or td3bc | iql (offline, from --data)")
      ->required()
      ->check(CLI::IsMember({"sac", "td3bc", "iql"}));
  app.add_option("--env", envName, "halfcheetah | hopper | walker2d")->required();
  app.add_option("--steps", loop.total_steps, "env steps (online) or updates (offline) to train for, in total")
      ->required();
  app.add_option("--seed", loop.seed, "seed of networks, noise and env resets")->default_val(0);
  app.add_option("--out", loop.out_dir, "run directory")->required();
  app.add_option("--eval-every", loop.eval_every, "steps between evaluations")->capture_default_str();
  app.add_option("--eval-episodes", loop.eval_episodes, "deterministic episodes per evaluation")->capture_default_str();
  app.add_option("--checkpoint-every", loop.checkpoint_every, "steps between checkpoints")->capture_default_str();
  app.add_option("--warmup", loop.warmup_steps, "uniform random steps before the first update")->capture_default_str();
  app.add_option("--replay-size", replaySize, "replay buffer capacity")->capture_default_str();
  app.add_flag("--resume", loop.resume, "continue from DIR/checkpoint.h5 (and DIR/replay.h5) if present");
  app.add_flag("--no-replay-checkpoint", noReplayCheckpoint, "do not write DIR/replay.h5 at checkpoints");
  SacFlags sac;
  sac.add(app);
  Td3BcFlags td3bc;
  td3bc.add(app);
  IqlFlags iql;
  iql.add(app);
  OfflineFlags offline;
  offline.add(app);
  return corimp::tools::runTool(app, argc, argv, [&] {
    loop.env_name = envName;
    loop.command = commandLine(argc, argv);
    loop.save_replay = !noReplayCheckpoint;
    if (algo != "sac") {
      if (offline.data.empty()) throw corimp::Error("--algo " + algo + " trains offline: give --data FILE");
      const std::unique_ptr<corimp::MujocoEnv> evalEnv = corimp::makeEnv(envName);
      const int observationDim = evalEnv->observationDim(), actionDim = evalEnv->actionDim();
      if (!evalEnv->actionLow().isConstant(-1.0f) || !evalEnv->actionHigh().isConstant(1.0f)) {
        throw corimp::Error("env " + envName + ": TD3+BC and IQL here expect actions in [-1, 1]");
      }
      corimp::DatasetReadReport report;
      const corimp::Transitions raw =
          corimp::readDataset(offline.data, corimp::parseMissingAs(offline.missing_as), &report);
      corimp::OfflineDataOptions options;
      options.drop_incomplete_actions = offline.drop_incomplete_actions;
      options.normalize_states = !offline.no_state_normalization;
      options.scale_rewards = algo == "iql" && !iql.no_reward_scale;
      const corimp::OfflineData prepared =
          corimp::prepareOfflineData(raw, report, offline.data, envName, observationDim, actionDim, options);
      corimp::ReplayBuffer buffer(prepared.transitions, loop.seed + 3, offline.data);
      std::unique_ptr<corimp::Agent> agent;
      if (algo == "td3bc") {
        agent = td3bc.make(observationDim, actionDim, loop.seed, prepared.normalizer);
        loop.batch_size = td3bc.batch_size;
      } else {
        agent = iql.make(observationDim, actionDim, loop.seed, prepared.normalizer, loop.total_steps);
        loop.batch_size = iql.batch_size;
      }
      std::fprintf(stderr, "%s: %ld rows, %ld transitions to train on (%ld dropped for a missing action), reward scale %g\n",
                   offline.data.c_str(), long(prepared.rows_read), long(buffer.size()),
                   long(prepared.rows_incomplete_dropped), prepared.reward_scale);
      const corimp::TrainingSummary summary = corimp::runTraining(*agent, buffer, nullptr, *evalEnv, loop);
      nlohmann::json result = finalScore(loop.out_dir + "/curve.csv");
      result.update({{"algorithm", algo},
                     {"env", envName},
                     {"data", offline.data},
                     {"seed", loop.seed},
                     {"steps", summary.steps},
                     {"best_score", summary.best_score},
                     {"best_step", summary.best_step},
                     {"dataset",
                      {{"rows_read", prepared.rows_read},
                       {"transitions", buffer.size()},
                       {"rows_incomplete_dropped", prepared.rows_incomplete_dropped},
                       {"rows_unknown_next", prepared.rows_unknown_next},
                       {"derived_next_observations", report.derived_next_observations},
                       {"reward_scale", prepared.reward_scale},
                       {"normalized_states", !prepared.normalizer.empty()}}},
                     {"command", loop.command}});
      corimp::tools::writeJson(loop.out_dir + "/summary.json", result);
      std::printf("%s %s: %ld updates, final score %.1f (mean of the last %zu evaluations), best %.1f at step %ld\n",
                  algo.c_str(), envName.c_str(), long(summary.steps), result["final_score"].get<double>(),
                  result["last_scores"].size(), summary.best_score, long(summary.best_step));
      return;
    }
    const std::unique_ptr<corimp::MujocoEnv> trainEnv = corimp::makeEnv(envName);
    const std::unique_ptr<corimp::MujocoEnv> evalEnv = corimp::makeEnv(envName);
    std::unique_ptr<corimp::Agent> agent = sac.make(trainEnv->observationDim(), trainEnv->actionDim(), loop.seed);
    loop.batch_size = sac.config.batch_size;
    corimp::ReplayBuffer buffer(replaySize, trainEnv->observationDim(), trainEnv->actionDim(), loop.seed + 3);
    const corimp::TrainingSummary summary = corimp::runTraining(*agent, buffer, trainEnv.get(), *evalEnv, loop);
    std::printf("%s %s: %ld steps, last eval return %.1f +- %.1f (normalised %.1f), best %.1f at step %ld\n",
                algo.c_str(), envName.c_str(), long(summary.steps), summary.last_evaluation.mean_return,
                summary.last_evaluation.std_return, summary.last_evaluation.mean_normalized, summary.best_score,
                long(summary.best_step));
  });
}
