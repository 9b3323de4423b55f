// gait_dataset OUT: rolls sim_node's built-in scripted gait out in a MuJoCo env into a D4RL-style dataset,
// so impute_dataset can train the model the live demo (launch/sim_demo.launch) repairs with.
#include "corimp/data/hdf5_dataset.h"
#include "corimp/ros/scripted_gait.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Roll out sim_node's scripted gait (same formula, same time base) into a D4RL-style dataset",
               "gait_dataset"};
  std::string out, env_name;
  long steps = 0;
  double frequency = 0.0, amplitude = 0.0, noise = 0.0;
  std::uint64_t seed = 0;
  app.add_option("out", out, "output dataset (.hdf5), written atomically")->required();
  app.add_option("--env", env_name, "halfcheetah, hopper or walker2d")->default_val("halfcheetah");
  app.add_option("--steps", steps, "control steps to record")->default_val(20000)->check(CLI::PositiveNumber);
  app.add_option("--frequency", frequency, "gait frequency in Hz of sim time (sim.yaml gait_frequency)")
      ->default_val(1.5);
  app.add_option("--amplitude", amplitude, "gait amplitude (sim.yaml gait_amplitude)")->default_val(0.8);
  app.add_option("--noise", noise, "std of the per-step action noise (sim.yaml gait_noise)")->default_val(0.05);
  app.add_option("--seed", seed, "seed of the env resets and the action noise")->default_val(1);
  return corimp::tools::runTool(app, argc, argv, [&] {
    auto env = corimp::makeEnv(env_name);
    corimp::ScriptedGait gait(env->actionDim(), frequency, amplitude, noise, seed);
    const Eigen::Index n = steps;
    corimp::Transitions data;
    data.observations.resize(n, env->observationDim());
    data.next_observations.resize(n, env->observationDim());
    data.actions.resize(n, env->actionDim());
    data.rewards.resize(n);
    data.terminals.resize(n);
    data.timeouts.resize(n);
    data.action_mask = corimp::ActionMask::Ones(n, env->actionDim());
    std::uint64_t episode = 0;
    corimp::VectorF observation = env->reset(seed);
    corimp::StepResult result;
    for (Eigen::Index k = 0; k < n; ++k) {
      // sim_node's time base: step k acts at sim time (k + 1) · dt, episodes do not restart the gait
      const corimp::VectorF& action = gait.act(static_cast<double>(k + 1) * env->dt());
      env->step(action, result);
      data.observations.row(k) = observation.transpose();
      data.actions.row(k) = action.transpose().cwiseMax(-1.0f).cwiseMin(1.0f);
      data.rewards[k] = static_cast<float>(result.reward);
      data.terminals[k] = result.terminated;
      data.timeouts[k] = result.truncated;
      data.next_observations.row(k) = result.observation.transpose();
      observation = result.terminated || result.truncated ? env->reset(seed + ++episode) : result.observation;
    }
    data.metadata = {{"env", env_name},
                     {"policy", "scripted_gait"},
                     {"gait", "frequency=" + std::to_string(frequency) + " amplitude=" + std::to_string(amplitude) +
                                  " noise=" + std::to_string(noise)},
                     {"seed", std::to_string(seed)}};
    corimp::writeDataset(out, data);
    std::printf("%s: %ld steps of the scripted gait in %s\n", out.c_str(), steps, env_name.c_str());
  });
}
