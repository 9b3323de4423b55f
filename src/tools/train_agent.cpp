// train_agent --algo sac --env E --steps N --seed S --out DIR: trains an agent with the shared
// training loop (rl/training_loop.h) through rl/agent_training.h, as train_agent_node does. Each
// algorithm contributes its flags below; the offline ones (td3bc, iql) train from --data FILE, any
// D4RL-format file including corrupted and repaired ones, and write DIR/summary.json with the final
// score (mean of the last five evaluations). Ctrl-C (SIGINT) or SIGTERM stops between two updates
// after writing a checkpoint, so `--resume` continues exactly there.
#include <atomic>
#include <csignal>
#include <memory>
#include <sstream>

#include "corimp/rl/agent_training.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

namespace {

std::atomic<bool> stopRequested{false};
extern "C" void requestStop(int) { stopRequested = true; }

std::vector<int> parseSizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) sizes.push_back(std::stoi(item));
  if (sizes.empty()) throw corimp::Error("--hidden: expected comma-separated layer widths, got '" + text + "'");
  return sizes;
}

/// SAC's flags (defaults: rlkit examples/sac.py).
void addSacFlags(CLI::App& app, corimp::SacConfig& config, std::string& hidden) {
  auto* group = app.add_option_group("sac", "SAC (--algo sac) hyper-parameters");
  group->add_option("--sac-hidden", hidden, "hidden layer widths of policy and Q networks")->capture_default_str();
  group->add_option("--sac-policy-lr", config.policy_lr, "policy and alpha learning rate")->capture_default_str();
  group->add_option("--sac-qf-lr", config.qf_lr, "Q learning rate")->capture_default_str();
  group->add_option("--sac-discount", config.discount, "discount gamma")->capture_default_str();
  group->add_option("--sac-tau", config.soft_target_tau, "target Polyak rate")->capture_default_str();
  group->add_option("--sac-reward-scale", config.reward_scale, "reward scale")->capture_default_str();
}

/// TD3+BC's flags (defaults: the paper's, sfujim/TD3_BC).
void addTd3BcFlags(CLI::App& app, corimp::AgentTrainingSettings& s) {
  corimp::Td3BcConfig& config = s.td3bc;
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
  group->add_option("--td3bc-batch", s.td3bc_batch, "minibatch size")->capture_default_str();
}

/// IQL's flags (defaults: the paper's locomotion settings, CORL's iql.py).
void addIqlFlags(CLI::App& app, corimp::AgentTrainingSettings& s, bool& noRewardScale) {
  corimp::IqlConfig& config = s.iql;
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
  group->add_flag("--iql-no-reward-scale", noRewardScale,
                  "train on raw rewards instead of r * 1000 / (max - min episode return)");
  group->add_option("--iql-batch", s.iql_batch, "minibatch size")->capture_default_str();
}

/// The offline data flags (TD3+BC and IQL).
void addOfflineFlags(CLI::App& app, corimp::AgentTrainingSettings& s, bool& noStateNormalization) {
  auto* group = app.add_option_group("offline", "offline algorithms (--algo td3bc | iql)");
  group->add_option("--data", s.data, "D4RL-format HDF5 dataset to train on");
  group->add_flag("--drop-incomplete-actions", s.drop_incomplete_actions,
                  "drop rows with any missing action (the 'discard' baseline); by default the mask is ignored "
                  "and the stored actions, imputed or not, are used");
  group->add_flag("--no-state-normalization", noStateNormalization,
                  "train on raw states instead of (s - mean) / (std + 1e-3)");
  corimp::tools::addMissingAsFlag(*group, s.missing_as);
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
  corimp::AgentTrainingSettings settings;
  corimp::TrainingLoopConfig& loop = settings.loop;
  bool noReplayCheckpoint = false, noStateNormalization = false, noRewardScale = false;
  std::string sacHidden = "256,256";
  app.add_option("--algo", settings.algo, "algorithm: sac (online) or td3bc | iql (offline, from --data)")
      ->required()
      ->check(CLI::IsMember(corimp::agentAlgorithms()));
  app.add_option("--env", loop.env_name, "halfcheetah | hopper | walker2d")->required();
  app.add_option("--steps", loop.total_steps, "env steps (online) or updates (offline) to train for, in total")
      ->required();
  app.add_option("--seed", loop.seed, "seed of networks, noise and env resets")->default_val(0);
  app.add_option("--out", loop.out_dir, "run directory")->required();
  app.add_option("--eval-every", loop.eval_every, "steps between evaluations")->capture_default_str();
  app.add_option("--eval-episodes", loop.eval_episodes, "deterministic episodes per evaluation")->capture_default_str();
  app.add_option("--checkpoint-every", loop.checkpoint_every, "steps between checkpoints")->capture_default_str();
  app.add_option("--warmup", loop.warmup_steps, "uniform random steps before the first update")->capture_default_str();
  app.add_option("--replay-size", settings.replay_size, "replay buffer capacity")->capture_default_str();
  app.add_flag("--resume", loop.resume, "continue from DIR/checkpoint.h5 (and DIR/replay.h5) if present");
  app.add_flag("--no-replay-checkpoint", noReplayCheckpoint, "do not write DIR/replay.h5 at checkpoints");
  addSacFlags(app, settings.sac, sacHidden);
  addTd3BcFlags(app, settings);
  addIqlFlags(app, settings, noRewardScale);
  addOfflineFlags(app, settings, noStateNormalization);
  return corimp::tools::runTool(app, argc, argv, [&] {
    loop.command = commandLine(argc, argv);
    loop.save_replay = !noReplayCheckpoint;
    settings.normalize_states = !noStateNormalization;
    settings.iql_scale_rewards = !noRewardScale;
    settings.sac.hidden_sizes = parseSizes(sacHidden);
    if (settings.algo != "sac" && settings.data.empty())
      throw corimp::Error("--algo " + settings.algo + " trains offline: give --data FILE");
    const std::unique_ptr<corimp::MujocoEnv> evalEnv = corimp::makeEnv(loop.env_name);
    const std::unique_ptr<corimp::MujocoEnv> trainEnv =
        settings.algo == "sac" ? corimp::makeEnv(loop.env_name) : nullptr;
    std::signal(SIGINT, requestStop);
    std::signal(SIGTERM, requestStop);
    loop.stop_requested = [] { return stopRequested.load(); };
    corimp::AgentTraining training(settings, *evalEnv, trainEnv.get());
    if (training.offline()) std::fprintf(stderr, "%s\n", training.description().c_str());
    const corimp::AgentTrainingResult result = training.run();
    const corimp::TrainingSummary& summary = result.summary;
    if (summary.stopped) {
      std::printf("%s %s: stopped at step %ld, checkpoint written; continue with --resume\n", settings.algo.c_str(),
                  loop.env_name.c_str(), long(summary.steps));
      return;
    }
    if (training.offline()) {
      const nlohmann::json& json = result.summary_json;
      std::printf("%s %s: %ld updates, final score %.1f (mean of the last %zu evaluations), best %.1f at step %ld\n",
                  settings.algo.c_str(), loop.env_name.c_str(), long(summary.steps), json["final_score"].get<double>(),
                  json["last_scores"].size(), summary.best_score, long(summary.best_step));
      return;
    }
    std::printf("%s %s: %ld steps, last eval return %.1f +- %.1f (normalised %.1f), best %.1f at step %ld\n",
                settings.algo.c_str(), loop.env_name.c_str(), long(summary.steps), summary.last_evaluation.mean_return,
                summary.last_evaluation.std_return, summary.last_evaluation.mean_normalized, summary.best_score,
                long(summary.best_step));
  });
}
