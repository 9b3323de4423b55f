// gait_dataset OUT: rolls sim_node's built-in scripted gait out in a MuJoCo env into a D4RL-style dataset
// (collectRollouts, as make_dataset does with a policy file), so impute_dataset can train the model the
// live demo (launch/sim_demo.launch) repairs with.
#include "corimp/sim/collect_dataset.h"
#include "corimp/sim/make_env.h"
#include "corimp/sim/scripted_gait.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Roll out sim_node's scripted gait (same formula, same time base) into a D4RL-style dataset",
               "gait_dataset"};
  std::string out, env_name;
  long steps = 0;
  corimp::GaitSettings gait;
  std::uint64_t seed = 0;
  app.add_option("out", out, "output dataset (.hdf5), written atomically")->required();
  app.add_option("--env", env_name, "halfcheetah, hopper or walker2d")->default_val("halfcheetah");
  app.add_option("--steps", steps, "control steps to record")->default_val(20000)->check(CLI::PositiveNumber);
  app.add_option("--frequency", gait.frequency, "gait frequency in Hz of sim time (sim.yaml gait_frequency)")
      ->default_val(1.5);
  app.add_option("--amplitude", gait.amplitude, "gait amplitude (sim.yaml gait_amplitude)")->default_val(0.8);
  app.add_option("--noise", gait.noise, "std of the per-step action noise (sim.yaml gait_noise)")->default_val(0.05);
  app.add_option("--seed", seed, "seed of the env resets and the action noise (as sim_node's seed)")->default_val(1);
  return corimp::tools::runTool(app, argc, argv, [&] {
    auto env = corimp::makeEnv(env_name);
    corimp::ScriptedGait actor(env->observationDim(), env->actionDim(), env->dt(), gait, seed);
    corimp::DatasetWriter writer(out, env->observationDim(), env->actionDim(), {}, env->model().nq, env->model().nv);
    corimp::RolloutOptions options;
    options.rows = steps;
    options.seed = seed;
    options.max_episode_steps = env->task().max_episode_steps;
    corimp::collectRollouts(*env, &actor, options, writer);
    writer.finish({{"env", env_name},
                   {"policy", "scripted_gait"},
                   {"gait", "frequency=" + std::to_string(gait.frequency) + " amplitude=" +
                                std::to_string(gait.amplitude) + " noise=" + std::to_string(gait.noise)},
                   {"seed", std::to_string(seed)}});
    std::printf("%s: %ld steps of the scripted gait in %s\n", out.c_str(), steps, env_name.c_str());
  });
}
