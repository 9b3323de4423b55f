// evaluate_policy --env E --policy FILE --episodes 10 --seed S: the shared evaluation protocol
// (rl/evaluation.h) on a policy file; mean ± std return and D4RL-normalised score.
#include "corimp/rl/evaluation.h"
#include "corimp/rl/policy_file.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Evaluate a policy file: episodes on seeds seed+100+k, mean/std return, normalised score",
               "evaluate_policy"};
  std::string envName, policyPath, jsonPath;
  int episodes = 10;
  std::uint64_t seed = 0;
  bool stochastic = false;
  app.add_option("--env", envName, "halfcheetah | hopper | walker2d")->required();
  app.add_option("--policy", policyPath, "policy file (.h5) written by train_agent")->required();
  app.add_option("--episodes", episodes, "evaluation episodes")->capture_default_str();
  app.add_option("--seed", seed, "episode k is reset with seed + 100 + k")->capture_default_str();
  app.add_flag("--stochastic", stochastic, "sample actions (as datasets do) instead of the deterministic mode");
  app.add_option("--json", jsonPath, "also write the result as JSON");
  return corimp::tools::runTool(app, argc, argv, [&] {
    const std::unique_ptr<corimp::MujocoEnv> env = corimp::makeEnv(envName);
    corimp::LoadedPolicy loaded = corimp::loadPolicyFile(policyPath);
    corimp::checkPolicyFitsEnv(loaded, policyPath, envName, env->observationDim(), env->actionDim());
    const auto mode = stochastic ? corimp::ActionMode::Stochastic : corimp::ActionMode::Deterministic;
    const corimp::EvaluationResult result = corimp::evaluatePolicy(*env, *loaded.policy, episodes, seed, mode);
    std::printf("%s on %s (%s, %d episodes, seed %lu): return %.1f +- %.1f, normalised %.1f +- %.1f\n",
                policyPath.c_str(), envName.c_str(), stochastic ? "stochastic" : "deterministic", episodes,
                static_cast<unsigned long>(seed), result.mean_return, result.std_return, result.mean_normalized,
                result.std_normalized);
    if (!jsonPath.empty()) {
      nlohmann::json json = result.toJson();
      json["policy"] = policyPath;
      json["env"] = envName;
      json["mode"] = stochastic ? "stochastic" : "deterministic";
      json["seed"] = seed;
      json["policy_training_step"] = loaded.info.training_step;
      corimp::writeJsonFile(jsonPath, json);
    }
  });
}
