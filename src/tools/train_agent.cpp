// train_agent --algo sac --env E --steps N --seed S --out DIR: trains an agent with the shared
// training loop (rl/training_loop.h). Each algorithm contributes its flags and its constructor below;
// offline algorithms (TD3+BC, IQL) add a branch that fills the buffer from --data.
#include <memory>
#include <sstream>

#include "corimp/rl/sac.h"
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
  app.add_option("--algo", algo, "algorithm")->required()->check(CLI::IsMember({"sac"}));
  app.add_option("--env", envName, "halfcheetah | hopper | walker2d")->required();
  app.add_option("--steps", loop.total_steps, "env steps (online) to train for, in total")->required();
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
  return corimp::tools::runTool(app, argc, argv, [&] {
    loop.env_name = envName;
    loop.command = commandLine(argc, argv);
    loop.save_replay = !noReplayCheckpoint;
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
