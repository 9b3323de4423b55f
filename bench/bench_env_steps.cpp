// Env steps per CPU-second (one core) per locomotion task with uniform random actions, observation
// building included, next to the peer: a bare mj_step loop replaying the same episodes on the same
// model, i.e. the physics alone.
// Also the mean return of a uniformly random policy next to D4RL's random reference returns.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "corimp/data/error.h"
#include "corimp/metrics/d4rl_score.h"
#include "corimp/sim/locomotion_task.h"
#include "corimp/sim/make_env.h"

namespace {

// CPU time of this thread: on a machine shared with other jobs it measures the work of one core,
// where wall-clock time would also count the time other processes held the core.
double threadSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

void fillRandom(std::mt19937_64& rng, corimp::VectorF& action) {
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (int i = 0; i < action.size(); ++i) action[i] = uniform(rng);
}

// The actions of the timed run, drawn before timing so neither side pays for the random numbers.
corimp::MatrixF randomActions(int steps, int dim, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  corimp::MatrixF actions(steps, dim);
  for (int i = 0; i < actions.size(); ++i) actions.data()[i] = uniform(rng);
  return actions;
}

// What the env did in the timed run, so the peer can replay exactly the same physics.
struct Rollout {
  std::vector<corimp::VectorD> start_qpos;  ///< state after each reset
  std::vector<corimp::VectorD> start_qvel;
  std::vector<int> lengths;  ///< steps of each episode
  corimp::VectorD final_qpos;
};

// Env steps/s through MujocoEnv::step(action, result), resetting whenever an episode ends.
double envStepsPerSecond(corimp::MujocoEnv& env, const corimp::MatrixF& actions, std::uint64_t seed, Rollout& rollout) {
  corimp::VectorF action(env.actionDim());
  corimp::StepResult result;
  const double start = threadSeconds();
  std::uint64_t episode = 0;
  for (int t = 0; t < actions.rows(); ++t) {
    if (t == 0 || result.terminated || result.truncated) {
      if (t > 0) rollout.lengths.push_back(env.elapsedSteps());
      env.reset(seed + episode++);
      rollout.start_qpos.emplace_back(env.qpos());
      rollout.start_qvel.emplace_back(env.qvel());
    }
    action = actions.row(t).transpose();
    env.step(action, result);
  }
  const double rate = actions.rows() / (threadSeconds() - start);
  rollout.lengths.push_back(env.elapsedSteps());
  rollout.final_qpos = env.qpos();
  return rate;
}

// The peer: a bare MuJoCo loop replaying the same episodes (same start states, ctrl and frame skip)
// on a private copy of the model, without observation, reward or termination logic.
double physicsStepsPerSecond(const corimp::MujocoEnv& env, const corimp::MatrixF& actions, const Rollout& rollout,
                             bool& same_trajectory) {
  mjModel* model = mj_copyModel(nullptr, &env.model());
  mjData* data = mj_makeData(model);
  const int frame_skip = env.task().frame_skip;
  const double start = threadSeconds();
  int t = 0;
  for (std::size_t e = 0; e < rollout.lengths.size(); ++e) {
    mj_resetData(model, data);
    std::copy(rollout.start_qpos[e].data(), rollout.start_qpos[e].data() + model->nq, data->qpos);
    std::copy(rollout.start_qvel[e].data(), rollout.start_qvel[e].data() + model->nv, data->qvel);
    mj_forward(model, data);
    for (int k = 0; k < rollout.lengths[e]; ++k, ++t) {
      for (int i = 0; i < model->nu; ++i) data->ctrl[i] = actions(t, i);
      for (int s = 0; s < frame_skip; ++s) mj_step(model, data);
    }
  }
  const double rate = t / (threadSeconds() - start);
  same_trajectory = t == actions.rows() && std::equal(data->qpos, data->qpos + model->nq, rollout.final_qpos.data());
  mj_deleteData(data);
  mj_deleteModel(model);
  return rate;
}

struct ReturnStats {
  double mean = 0.0;
  double std = 0.0;
  double mean_length = 0.0;
};

ReturnStats randomPolicyReturns(corimp::MujocoEnv& env, int episodes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  corimp::VectorF action(env.actionDim());
  corimp::StepResult result;
  double sum = 0.0, sum_sq = 0.0, length = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(seed + e);
    double episode_return = 0.0;
    do {
      fillRandom(rng, action);
      env.step(action, result);
      episode_return += result.reward;
    } while (!result.terminated && !result.truncated);
    sum += episode_return;
    sum_sq += episode_return * episode_return;
    length += env.elapsedSteps();
  }
  ReturnStats stats;
  stats.mean = sum / episodes;
  stats.std = std::sqrt(std::max(0.0, sum_sq / episodes - stats.mean * stats.mean));
  stats.mean_length = length / episodes;
  return stats;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Env steps/s and random-policy returns of the MuJoCo locomotion envs"};
  int steps = 50000;
  int rounds = 3;
  int episodes = 100;
  std::uint64_t seed = 0;
  std::string json_path;
  app.add_option("--steps", steps, "env steps per timed round")->check(CLI::PositiveNumber);
  app.add_option("--rounds", rounds, "timed rounds per side; the best is reported")->check(CLI::PositiveNumber);
  app.add_option("--episodes", episodes, "random-policy episodes per env")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of resets and random actions");
  app.add_option("--json", json_path, "also write the results to this JSON file");
  CLI11_PARSE(app, argc, argv);

  nlohmann::json results = nlohmann::json::array();
  std::printf("rates are steps per CPU-second of one thread, best of %d rounds of %d steps\n", rounds, steps);
  std::printf("%-12s %14s %16s %7s %22s %12s %8s\n", "env", "env steps/s", "mj_step loop/s", "ratio",
              "random return (std)", "D4RL random", "ep len");
  try {
    for (const std::string& name : corimp::locomotionTaskNames()) {
      auto env = corimp::makeEnv(name);
      const corimp::MatrixF actions = randomActions(steps, env->actionDim(), seed);
      // Alternate the two sides and keep each one's best round: the machine is shared.
      double env_rate = 0.0, physics_rate = 0.0;
      for (int round = 0; round < rounds; ++round) {
        Rollout rollout;
        env_rate = std::max(env_rate, envStepsPerSecond(*env, actions, seed, rollout));
        bool same_trajectory = false;
        physics_rate = std::max(physics_rate, physicsStepsPerSecond(*env, actions, rollout, same_trajectory));
        if (!same_trajectory) throw corimp::Error(name + ": the mj_step replay left the env's trajectory");
      }
      const ReturnStats stats = randomPolicyReturns(*env, episodes, seed);
      const double reference = corimp::d4rlReference(name).random_return;
      std::printf("%-12s %14.0f %16.0f %7.2f %13.1f (%6.1f) %12.2f %8.1f\n", name.c_str(), env_rate, physics_rate,
                  env_rate / physics_rate, stats.mean, stats.std, reference, stats.mean_length);
      results.push_back({{"env", name},
                         {"env_steps_per_s", env_rate},
                         {"mj_step_loop_steps_per_s", physics_rate},
                         {"random_return_mean", stats.mean},
                         {"random_return_std", stats.std},
                         {"random_episode_length", stats.mean_length},
                         {"d4rl_random_return", reference},
                         {"episodes", episodes},
                         {"timed_steps", steps},
                         {"rounds", rounds}});
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_env_steps: %s\n", e.what());
    return 1;
  }
  if (!json_path.empty()) std::ofstream(json_path) << results.dump(2) << "\n";
  return 0;
}
