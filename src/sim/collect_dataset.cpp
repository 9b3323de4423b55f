#include "corimp/sim/collect_dataset.h"

#include <random>

#include "corimp/data/error.h"

namespace corimp {
namespace {

constexpr Eigen::Index kChunkRows = 4096;

// splitmix64: decorrelated per-episode reset seeds from one run seed
std::uint64_t mix(std::uint64_t value) {
  value += 0x9E3779B97F4A7C15ull;
  value = (value ^ (value >> 30)) * 0xBF58476D1CE4E5B9ull;
  value = (value ^ (value >> 27)) * 0x94D049BB133111EBull;
  return value ^ (value >> 31);
}

TransitionsShape shapeOf(const MujocoEnv& env) {
  return {env.observationDim(), env.actionDim(), env.model().nq, env.model().nv};
}

}  // namespace

std::uint64_t policyNoiseSeed(std::uint64_t seed) { return mix(seed ^ 0x5A5A5A5Aull); }

std::uint64_t episodeResetSeed(std::uint64_t seed, std::int64_t episode) {
  return mix(seed + static_cast<std::uint64_t>(episode));
}

RolloutSummary collectRollouts(MujocoEnv& env, Policy* policy, const RolloutOptions& options, DatasetWriter& writer,
                               const ProgressHooks<RolloutProgress>& progress) {
  if (options.rows < 1) throw Error("collectRollouts: rows must be positive, got " + std::to_string(options.rows));
  if (policy != nullptr &&
      (policy->observationDim() != env.observationDim() || policy->actionDim() != env.actionDim())) {
    throw Error("collectRollouts: policy dims " + std::to_string(policy->observationDim()) + "/" +
                std::to_string(policy->actionDim()) + " do not match env " + env.name());
  }
  if (policy != nullptr) policy->seedNoise(policyNoiseSeed(options.seed));
  std::mt19937_64 actionRng(mix(options.seed ^ 0xA5A5A5A5ull));
  const VectorF low = env.actionLow(), high = env.actionHigh();
  VectorF randomAction(env.actionDim());

  RolloutSummary summary;
  const TransitionsShape shape = shapeOf(env);
  Transitions chunk = emptyTransitions(kChunkRows, shape);
  chunk.action_mask.setOnes();  // every action is observed
  Eigen::Index filled = 0;
  auto flush = [&] {
    if (filled == kChunkRows) {
      writer.append(chunk);
    } else if (filled > 0) {
      Transitions tail = emptyTransitions(filled, shape);
      copyTransitionRows(chunk, 0, filled, tail);
      writer.append(tail);
    }
    filled = 0;
  };

  std::int64_t episode = 0;
  VectorF observation = env.reset(episodeResetSeed(options.seed, episode));
  StepResult result;
  int t = 0;
  double episodeReturn = 0.0;
  for (std::int64_t row = 0; row < options.rows; ++row) {
    const VectorF* action = &randomAction;
    if (policy != nullptr) {
      action = &policy->act(observation, ActionMode::Stochastic);
    } else {
      for (int j = 0; j < env.actionDim(); ++j)
        randomAction(j) = std::uniform_real_distribution<float>(low(j), high(j))(actionRng);
    }
    chunk.qpos.row(filled) = env.qpos().cast<float>().transpose();
    chunk.qvel.row(filled) = env.qvel().cast<float>().transpose();
    chunk.observations.row(filled) = observation.transpose();
    chunk.actions.row(filled) = action->transpose();
    env.step(*action, result);
    ++t;
    episodeReturn += result.reward;
    const bool timeout = t == options.max_episode_steps || (result.truncated && !result.terminated);
    const bool terminal = !timeout && result.terminated;
    const bool lastRow = row + 1 == options.rows;
    chunk.rewards(filled) = static_cast<float>(result.reward);
    chunk.terminals(filled) = terminal;
    chunk.timeouts(filled) = timeout || (lastRow && !terminal);
    chunk.next_observations.row(filled) = result.observation.transpose();
    summary.terminals += terminal;
    summary.timeouts += chunk.timeouts(filled);
    if (++filled == kChunkRows) flush();
    if (terminal || timeout) {
      summary.episode_returns.push_back(episodeReturn);
      observation = env.reset(episodeResetSeed(options.seed, ++episode));
      t = 0;
      episodeReturn = 0.0;
    } else {
      observation = result.observation;
    }
    if ((row + 1) % 1000 == 0) {
      progress.tell({row + 1, options.rows});
      if (progress.stopRequested())
        throw Error("collectRollouts: stopped after " + std::to_string(row + 1) + " of " +
                    std::to_string(options.rows) + " rows");
    }
  }
  flush();
  summary.rows = options.rows;
  return summary;
}

}  // namespace corimp
