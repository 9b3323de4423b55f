#include "corimp/rl/evaluation.h"

#include <algorithm>
#include <cmath>

#include "corimp/data/error.h"
#include "corimp/metrics/d4rl_score.h"

namespace corimp {
namespace {

void meanAndStd(const std::vector<double>& values, double& mean, double& std) {
  mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  std = std::sqrt(squares / static_cast<double>(values.size()));
}

}  // namespace

nlohmann::json EvaluationResult::toJson() const {
  nlohmann::json json = {{"episodes", returns.size()},
                         {"returns", returns},
                         {"lengths", lengths},
                         {"mean_return", mean_return},
                         {"std_return", std_return}};
  if (has_normalized) {
    json["mean_normalized"] = mean_normalized;
    json["std_normalized"] = std_normalized;
  }
  return json;
}

EvaluationResult evaluatePolicy(Env& env, Policy& policy, int episodes, std::uint64_t seed, ActionMode mode,
                                int maxEpisodeSteps) {
  if (episodes < 1) throw Error("evaluatePolicy: episodes must be at least 1, got " + std::to_string(episodes));
  if (policy.observationDim() != env.observationDim() || policy.actionDim() != env.actionDim()) {
    throw Error("evaluatePolicy: policy dims " + std::to_string(policy.observationDim()) + "/" +
                std::to_string(policy.actionDim()) + " do not match env " + env.name() + " (" +
                std::to_string(env.observationDim()) + "/" + std::to_string(env.actionDim()) + ")");
  }
  if (mode == ActionMode::Stochastic) policy.seedNoise(seed);
  EvaluationResult result;
  for (int episode = 0; episode < episodes; ++episode) {
    VectorF observation = env.reset(seed + 100 + static_cast<std::uint64_t>(episode));
    double episodeReturn = 0.0;
    int steps = 0;
    bool done = false;
    while (!done && steps < maxEpisodeSteps) {
      StepResult step = env.step(policy.act(observation, mode));
      episodeReturn += step.reward;
      ++steps;
      done = step.terminated || step.truncated;
      observation.swap(step.observation);
    }
    result.returns.push_back(episodeReturn);
    result.lengths.push_back(steps);
  }
  meanAndStd(result.returns, result.mean_return, result.std_return);
  const std::vector<std::string> tasks = d4rlTasks();
  result.has_normalized = std::find(tasks.begin(), tasks.end(), env.name()) != tasks.end();
  if (result.has_normalized) {
    std::vector<double> normalized;
    for (double r : result.returns) normalized.push_back(d4rlNormalizedScore(env.name(), r));
    meanAndStd(normalized, result.mean_normalized, result.std_normalized);
  }
  return result;
}

}  // namespace corimp
