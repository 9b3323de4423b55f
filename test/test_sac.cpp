// SAC learns a tiny control task within a test's time: a point on a line, pushed by the action,
// rewarded for staying near the origin. A uniformly random policy scores about -24 per 50-step
// episode; a policy steering to the origin scores about -3.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "corimp/rl/evaluation.h"
#include "corimp/rl/policy_file.h"
#include "corimp/rl/sac.h"
#include "corimp/rl/training_loop.h"

namespace corimp {
namespace {

/// position p in [-1, 1] at reset; action a in [-1, 1] moves p by 0.1 a; reward -|p|; 50 steps.
class PointMass : public Env {
 public:
  std::string name() const override { return "pointmass"; }
  int observationDim() const override { return 1; }
  int actionDim() const override { return 1; }
  VectorF actionLow() const override { return VectorF::Constant(1, -1.0f); }
  VectorF actionHigh() const override { return VectorF::Constant(1, 1.0f); }
  VectorF reset(std::uint64_t seed) override {
    std::mt19937_64 rng(seed);
    position_ = std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng);
    steps_ = 0;
    return VectorF::Constant(1, position_);
  }
  StepResult step(const VectorF& action) override {
    position_ += 0.1f * std::clamp(action(0), -1.0f, 1.0f);
    ++steps_;
    StepResult result;
    result.observation = VectorF::Constant(1, position_);
    result.reward = -std::abs(position_);
    result.truncated = steps_ >= 50;
    return result;
  }

 private:
  float position_ = 0.0f;
  int steps_ = 0;
};

/// uniform actions in [-1, 1]
class RandomPolicy : public Policy {
 public:
  int observationDim() const override { return 1; }
  int actionDim() const override { return 1; }
  const VectorF& act(const VectorF&, ActionMode) override {
    action_ = VectorF::Constant(1, std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng_));
    return action_;
  }
  void seedNoise(std::uint64_t seed) override { rng_.seed(seed); }
  void saveActor(ModelState&) const override {}

 private:
  std::mt19937_64 rng_;
  VectorF action_;
};

TEST(Sac, LearnsPointMassFarBetterThanRandom) {
  PointMass trainEnv, evalEnv;
  RandomPolicy random;
  const double randomReturn = evaluatePolicy(evalEnv, random, 20, 0, ActionMode::Stochastic).mean_return;

  SacConfig config;
  config.hidden_sizes = {64, 64};
  config.batch_size = 128;
  Sac sac(1, 1, config, 1);
  ReplayBuffer buffer(100000, 1, 1, 2);
  TrainingLoopConfig loop;
  loop.total_steps = 4000;
  loop.warmup_steps = 500;
  loop.batch_size = config.batch_size;
  loop.eval_every = 1000;
  loop.checkpoint_every = 2000;
  loop.eval_episodes = 10;
  loop.out_dir = (std::filesystem::temp_directory_path() / "corimp_test_sac").string();
  loop.env_name = "pointmass";
  loop.progress_seconds = 1e9;
  std::filesystem::remove_all(loop.out_dir);
  const TrainingSummary summary = runTraining(sac, buffer, &trainEnv, evalEnv, loop);

  std::printf("random policy return %.2f, SAC after %ld steps %.2f (best %.2f at %ld)\n", randomReturn,
              long(summary.steps), summary.last_evaluation.mean_return, summary.best_score, long(summary.best_step));
  EXPECT_LT(randomReturn, -15.0);
  EXPECT_GT(summary.last_evaluation.mean_return, -8.0);
  EXPECT_EQ(sac.updates(), 4000 - 500 + 1);

  // The run left what later tools need: the curve, snapshots, the final actor and a checkpoint.
  for (const char* file : {"curve.csv", "curve.json", "actor_final.h5", "actor_best.h5", "checkpoint.h5", "replay.h5",
                           "snapshots/actor_000004000.h5"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(loop.out_dir) / file)) << file;
  }
  LoadedPolicy final = loadPolicyFile(loop.out_dir + "/actor_final.h5");
  EXPECT_EQ(final.info.algorithm, "sac");
  EXPECT_EQ(final.info.training_step, 4000);
  EXPECT_NEAR(evaluatePolicy(evalEnv, *final.policy, 10, 0).mean_return, summary.last_evaluation.mean_return, 1e-4);
}

TEST(Sac, ResumeContinuesFromTheCheckpoint) {
  PointMass trainEnv, evalEnv;
  SacConfig config;
  config.hidden_sizes = {32, 32};
  config.batch_size = 32;
  TrainingLoopConfig loop;
  loop.warmup_steps = 100;
  loop.batch_size = config.batch_size;
  loop.eval_every = 200;
  loop.checkpoint_every = 200;
  loop.eval_episodes = 2;
  loop.progress_seconds = 1e9;
  loop.out_dir = (std::filesystem::temp_directory_path() / "corimp_test_sac_resume").string();
  std::filesystem::remove_all(loop.out_dir);
  loop.total_steps = 400;
  {
    Sac sac(1, 1, config, 3);
    ReplayBuffer buffer(10000, 1, 1, 4);
    runTraining(sac, buffer, &trainEnv, evalEnv, loop);
  }
  loop.total_steps = 600;
  loop.resume = true;
  Sac resumed(1, 1, config, 99);
  ReplayBuffer buffer(10000, 1, 1, 5);
  const TrainingSummary summary = runTraining(resumed, buffer, &trainEnv, evalEnv, loop);
  EXPECT_EQ(summary.steps, 600);
  EXPECT_EQ(resumed.updates(), 600 - 100 + 1);  // the 301 updates before plus 200 after
  EXPECT_EQ(buffer.size(), 600);                // the replay buffer came back with the checkpoint
}

}  // namespace
}  // namespace corimp
