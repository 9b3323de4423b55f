#pragma once
// One agent training run from its settings: what train_agent (from flags) and train_agent_node (from
// ROS params) both do once the settings are read, so the tool and the node cannot drift apart. The
// constructor checks everything and reads the dataset, so bad input fails before any training; run()
// goes through the one training loop (rl/training_loop.h).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "corimp/data/setting_rule.h"
#include "corimp/rl/agent.h"
#include "corimp/rl/env.h"
#include "corimp/rl/iql.h"
#include "corimp/rl/offline_dataset.h"
#include "corimp/rl/replay_buffer.h"
#include "corimp/rl/sac.h"
#include "corimp/rl/td3_bc.h"
#include "corimp/rl/training_loop.h"

namespace corimp {

/// \brief Every setting of a run; defaults are train_agent's (each algorithm's paper defaults).
struct AgentTrainingSettings {
  std::string algo;         ///< sac (online) | td3bc | iql (offline, from `data`)
  TrainingLoopConfig loop;  ///< loop.env_name names the env; batch_size is set from the algorithm's
  // ---- offline (td3bc, iql) ----
  std::string data;                      ///< D4RL-format HDF5 file: raw, corrupted or repaired
  std::string missing_as = "none";       ///< how a file without action_mask marks missing actions
  bool drop_incomplete_actions = false;  ///< the "discard" baseline
  bool normalize_states = true;
  Td3BcConfig td3bc;
  int td3bc_batch = 256;
  IqlConfig iql;  ///< iql.max_steps is set to loop.total_steps
  int iql_batch = 256;
  bool iql_scale_rewards = true;  ///< r * 1000 / (max - min episode return)
  // ---- online (sac) ----
  SacConfig sac;
  std::int64_t replay_size = 1000000;
};

/// \brief How train_agent (a flag) and train_agent_node (a private param) name one setting.
struct AgentTrainingOption {
  enum class Flag {
    Optional,  ///< --flag VALUE, its default shown in --help; a bool: --flag sets it true
    Required,  ///< --flag VALUE, which must be given
    Negated,   ///< a bool that --flag sets false; the param holds the bool itself
    None       ///< no flag: a param of the node only
  };
  /// What a valid value of the setting is (data/setting_rule). Every run checks its settings against it
  /// (checkAgentTrainingSettings) and an experiment file's `agent:` section is read with it, so the tool, the node
  /// and an experiment refuse the same values.
  using Rule = SettingRule;
  const char* param;  ///< train_agent_node's private param (config/train.yaml)
  const char* flag;   ///< train_agent's flag; null with Flag::None
  /// train_agent's option group, which also says which algorithms read the setting (agentOptionAppliesTo):
  /// online (sac), sac, td3bc, iql, offline (td3bc and iql); "" = the loop's, every algorithm's
  const char* group;
  const char* help;  ///< what train_agent --help says of the flag
  /// a number's must be given: a rule that does not fit its field (Unchecked on a float) fails every run
  Rule rule = Rule::Unchecked;
  Flag kind = Flag::Optional;

  /// no setting of an agent is a name checked by its rule (firstBrokenRule asks)
  std::vector<std::string> validNames() const { return {}; }
};

/// Calls `visit(option, field)` for every setting train_agent and train_agent_node take, `field` being
/// the member of `settings` it sets, in train_agent's --help order. The tool's flags and the node's
/// params are both made from this one list, so neither can gain a setting the other lacks.
template <class Visit>
void forEachAgentTrainingOption(AgentTrainingSettings& settings, Visit&& visit) {
  using O = AgentTrainingOption;
  using F = AgentTrainingOption::Flag;
  using R = AgentTrainingOption::Rule;
  AgentTrainingSettings& s = settings;
  TrainingLoopConfig& loop = settings.loop;
  visit(O{"algo", "--algo", "", "algorithm: sac (online) or td3bc | iql (offline, from --data)", R::Unchecked,
          F::Required},
        s.algo);
  // Second, where an experiment's train commands have always named it: agentFlags writes the table's order, and
  // a run folder's trainings are only resumed while their commands stay the same (experiment/step_runner).
  visit(O{"data", "--data", "offline", "D4RL-format HDF5 dataset to train on"}, s.data);
  visit(O{"env", "--env", "", "halfcheetah | hopper | walker2d", R::Unchecked, F::Required}, loop.env_name);
  visit(O{"steps", "--steps", "", "env steps (online) or updates (offline) to train for, in total", R::Count,
          F::Required},
        loop.total_steps);
  visit(O{"seed", "--seed", "", "seed of networks, noise and env resets", R::AnyInteger}, loop.seed);
  visit(O{"out_dir", "--out", "", "run directory", R::Unchecked, F::Required}, loop.out_dir);
  visit(O{"eval_every", "--eval-every", "", "steps between evaluations", R::Count}, loop.eval_every);
  visit(O{"eval_episodes", "--eval-episodes", "", "deterministic episodes per evaluation", R::Count},
        loop.eval_episodes);
  visit(O{"checkpoint_every", "--checkpoint-every", "", "steps between checkpoints", R::Count}, loop.checkpoint_every);
  visit(O{"progress_period", nullptr, "", "seconds between progress lines and messages", R::NonNegative, F::None},
        loop.progress_seconds);
  visit(O{"warmup", "--warmup", "online", "uniform random steps before the first update", R::CountOrZero},
        loop.warmup_steps);
  visit(O{"replay_size", "--replay-size", "online", "replay buffer capacity", R::Count}, s.replay_size);
  visit(O{"resume", "--resume", "",
          "continue from DIR/checkpoint.h5 (and DIR/replay.h5) if present; IQL only with the --steps it started "
          "with, which its cosine learning-rate schedule spans"},
        loop.resume);
  visit(O{"replay_checkpoint", "--no-replay-checkpoint", "online", "do not write DIR/replay.h5 at checkpoints",
          R::Unchecked, F::Negated},
        loop.save_replay);
  // SAC (defaults: rlkit examples/sac.py)
  visit(O{"sac_hidden", "--sac-hidden", "sac", "hidden layer widths of policy and Q networks", R::Widths},
        s.sac.hidden_sizes);
  visit(O{"sac_policy_lr", "--sac-policy-lr", "sac", "policy and alpha learning rate", R::NonNegative},
        s.sac.policy_lr);
  visit(O{"sac_qf_lr", "--sac-qf-lr", "sac", "Q learning rate", R::NonNegative}, s.sac.qf_lr);
  visit(O{"sac_discount", "--sac-discount", "sac", "discount gamma", R::Fraction}, s.sac.discount);
  visit(O{"sac_tau", "--sac-tau", "sac", "target Polyak rate", R::Fraction}, s.sac.soft_target_tau);
  visit(O{"sac_reward_scale", "--sac-reward-scale", "sac", "reward scale", R::NonNegative}, s.sac.reward_scale);
  // TD3+BC (defaults: the paper's, sfujim/TD3_BC)
  visit(O{"td3bc_alpha", "--td3bc-alpha", "td3bc", "weight of the RL term against behaviour cloning", R::NonNegative},
        s.td3bc.alpha);
  visit(O{"td3bc_actor_lr", "--td3bc-actor-lr", "td3bc", "actor learning rate", R::NonNegative}, s.td3bc.actor_lr);
  visit(O{"td3bc_critic_lr", "--td3bc-critic-lr", "td3bc", "critic learning rate", R::NonNegative}, s.td3bc.critic_lr);
  visit(O{"td3bc_discount", "--td3bc-discount", "td3bc", "discount gamma", R::Fraction}, s.td3bc.discount);
  visit(O{"td3bc_tau", "--td3bc-tau", "td3bc", "target Polyak rate", R::Fraction}, s.td3bc.tau);
  visit(O{"td3bc_policy_noise", "--td3bc-policy-noise", "td3bc", "target-policy noise std", R::NonNegative},
        s.td3bc.policy_noise);
  visit(O{"td3bc_noise_clip", "--td3bc-noise-clip", "td3bc", "target-policy noise clip", R::NonNegative},
        s.td3bc.noise_clip);
  visit(O{"td3bc_policy_freq", "--td3bc-policy-freq", "td3bc", "critic updates per actor update", R::Count},
        s.td3bc.policy_freq);
  visit(O{"td3bc_batch", "--td3bc-batch", "td3bc", "minibatch size", R::Count}, s.td3bc_batch);
  // IQL (defaults: the paper's locomotion settings, CORL's iql.py)
  visit(O{"iql_expectile", "--iql-expectile", "iql", "expectile tau of the V loss", R::Fraction}, s.iql.expectile);
  visit(O{"iql_beta", "--iql-beta", "iql", "inverse temperature of the advantage weights", R::NonNegative}, s.iql.beta);
  visit(O{"iql_actor_lr", "--iql-actor-lr", "iql", "initial actor learning rate (cosine-decayed over --steps)",
          R::NonNegative},
        s.iql.actor_lr);
  visit(O{"iql_critic_lr", "--iql-critic-lr", "iql", "Q learning rate", R::NonNegative}, s.iql.critic_lr);
  visit(O{"iql_value_lr", "--iql-value-lr", "iql", "V learning rate", R::NonNegative}, s.iql.value_lr);
  visit(O{"iql_discount", "--iql-discount", "iql", "discount gamma", R::Fraction}, s.iql.discount);
  visit(O{"iql_tau", "--iql-tau", "iql", "target Polyak rate", R::Fraction}, s.iql.tau);
  visit(O{"iql_deterministic", "--iql-deterministic", "iql",
          "deterministic actor (CORL's hopper-medium setting) instead of the Gaussian one"},
        s.iql.deterministic_actor);
  visit(O{"iql_reward_scale", "--iql-no-reward-scale", "iql",
          "train on raw rewards instead of r * 1000 / (max - min episode return)", R::Unchecked, F::Negated},
        s.iql_scale_rewards);
  visit(O{"iql_batch", "--iql-batch", "iql", "minibatch size", R::Count}, s.iql_batch);
  // the offline data (TD3+BC and IQL)
  visit(O{"drop_incomplete_actions", "--drop-incomplete-actions", "offline",
          "drop rows with any missing action (the 'discard' baseline); by default the mask is ignored and the "
          "stored actions, imputed or not, are used"},
        s.drop_incomplete_actions);
  visit(O{"normalize_states", "--no-state-normalization", "offline",
          "train on raw states instead of (s - mean) / (std + 1e-3)", R::Unchecked, F::Negated},
        s.normalize_states);
  visit(O{"missing_as", "--missing-as", "offline",
          "how a file without 'action_mask' marks missing actions: none (all observed), nan or zero"},
        s.missing_as);
}

/// The algorithm names AgentTraining accepts.
const std::vector<std::string>& agentAlgorithms();

/// Whether a run of `algo` reads the setting, from the option's group: the loop's ("") every run,
/// online's sac, offline's td3bc and iql, an algorithm's group that algorithm.
bool agentOptionAppliesTo(const AgentTrainingOption& option, const std::string& algo);

/// The first setting, in the table's order, whose value breaks its option's rule (firstBrokenRule); none if all
/// keep theirs. Every setting is checked, those settings.algo does not read too (left alone, they hold their
/// defaults, which keep every rule).
std::optional<SettingBreak> brokenAgentRule(const AgentTrainingSettings& settings);

/// Throws Error on the first setting brokenAgentRule finds, naming its param, its train_agent flag, the rule and
/// the value: "td3bc_alpha (--td3bc-alpha) must be a finite number, not negative, got nan".
void checkAgentTrainingSettings(const AgentTrainingSettings& settings);

/// The train_agent arguments that give `settings` (algo, env, out_dir set) to a run of settings.algo, in the
/// table's order. A loop setting ("" group) that takes a value is always written (a command says what it trains,
/// how long, and how it is evaluated: --algo --env --steps --seed --out --eval-every --eval-episodes
/// --checkpoint-every); any other setting that takes a value only where it differs from train_agent's default
/// (--data, a hyper-parameter); a bool's flag where the bool has the value the flag gives (--resume,
/// --no-state-normalization); settings algo does not read never. So another algorithm's settings, or a setting
/// added to the table at its default, change no command: an experiment's run folder resumes a training only
/// while its command stays the same (experiment/step_runner), and a command shows what is not the paper's.
std::vector<std::string> agentFlags(const AgentTrainingSettings& settings);

/// \brief How a run ended.
struct AgentTrainingResult {
  TrainingSummary summary;
  nlohmann::json summary_json;  ///< finished offline runs: what out_dir/summary.json holds; null otherwise
};

/// \brief A checked, ready run: the agent, its replay buffer and (offline) the prepared dataset.
class AgentTraining {
 public:
  /// Throws Error naming the setting or file: unknown algorithm, a value its option's rule refuses
  /// (checkAgentTrainingSettings), a dataset that cannot be read or does not fit `evalEnv`. Online (sac) trains in
  /// `trainEnv`, which must be given.
  AgentTraining(AgentTrainingSettings settings, Env& evalEnv, Env* trainEnv);
  ~AgentTraining();

  bool offline() const { return settings_.algo != "sac"; }
  /// one line for logs: what the run trains on
  std::string description() const;
  /// Trains (resuming if settings.loop.resume). A finished offline run writes out_dir/summary.json:
  /// the final score (mean of the last five evaluations of the curve), best score, dataset facts.
  AgentTrainingResult run();

 private:
  AgentTrainingSettings settings_;
  Env& evalEnv_;
  Env* trainEnv_;
  OfflineData prepared_;
  DatasetReadReport report_;
  std::unique_ptr<ReplayBuffer> buffer_;
  std::unique_ptr<Agent> agent_;
};

}  // namespace corimp
