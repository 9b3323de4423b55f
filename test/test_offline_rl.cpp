// Offline RL: dataset preparation (checks, the discard baseline, D4RL's unknown last next state,
// normalisation, IQL's reward scale), checkpoint round trips, updates that allocate nothing, and
// short TD3+BC / IQL runs on a small point-reaching task that must beat a random policy widely.
#include <cblas.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "allocation_counter.h"
#include "corimp/data/error.h"
#include "corimp/rl/evaluation.h"
#include "corimp/rl/iql.h"
#include "corimp/rl/offline_dataset.h"
#include "corimp/rl/td3_bc.h"

namespace corimp {
namespace {

/// \brief Move a point in the plane to the origin: x' = x + 0.1 a, reward -|x'|, 50 steps.
class PointEnv : public Env {
 public:
  static constexpr int kSteps = 50;
  std::string name() const override { return "point"; }
  int observationDim() const override { return 2; }
  int actionDim() const override { return 2; }
  VectorF actionLow() const override { return VectorF::Constant(2, -1.0f); }
  VectorF actionHigh() const override { return VectorF::Constant(2, 1.0f); }
  VectorF reset(std::uint64_t seed) override {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    position_ = VectorF(2);
    position_ << uniform(rng), uniform(rng);
    steps_ = 0;
    return position_;
  }
  StepResult step(const VectorF& action) override {
    position_ += 0.1f * action.cwiseMax(-1.0f).cwiseMin(1.0f);
    ++steps_;
    return {position_, -static_cast<double>(position_.norm()), false, steps_ == kSteps};
  }

 private:
  VectorF position_;
  int steps_ = 0;
};

/// \brief Uniform random actions, the baseline a trained agent must beat.
class RandomPolicy : public Policy {
 public:
  int observationDim() const override { return 2; }
  int actionDim() const override { return 2; }
  const VectorF& act(const VectorF&, ActionMode) override {
    action_ = VectorF(2);
    for (int j = 0; j < 2; ++j) action_(j) = std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng_);
    return action_;
  }
  void seedNoise(std::uint64_t seed) override { rng_.seed(seed); }
  void saveActor(ModelState&) const override {}

 private:
  std::mt19937_64 rng_;
  VectorF action_;
};

// Episodes of a decent scripted policy (a = clip(-5 x) + N(0, 0.3²)), in D4RL's layout.
Transitions scriptedDataset(int episodes) {
  PointEnv env;
  std::mt19937_64 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.3f);
  const int rows = episodes * PointEnv::kSteps;
  Transitions data;
  data.observations.resize(rows, 2);
  data.actions.resize(rows, 2);
  data.rewards.resize(rows);
  data.terminals = FlagVector::Zero(rows);
  data.timeouts = FlagVector::Zero(rows);
  data.next_observations.resize(rows, 2);
  data.action_mask = ActionMask::Ones(rows, 2);
  int row = 0;
  for (int episode = 0; episode < episodes; ++episode) {
    VectorF observation = env.reset(1000 + episode);
    for (bool done = false; !done; ++row) {
      VectorF action = (-5.0f * observation).cwiseMax(-1.0f).cwiseMin(1.0f);
      for (int j = 0; j < 2; ++j) action(j) = std::clamp(action(j) + noise(rng), -1.0f, 1.0f);
      const StepResult result = env.step(action);
      data.observations.row(row) = observation.transpose();
      data.actions.row(row) = action.transpose();
      data.rewards(row) = static_cast<float>(result.reward);
      data.timeouts(row) = result.truncated;
      data.next_observations.row(row) = result.observation.transpose();
      observation = result.observation;
      done = result.truncated;
    }
  }
  return data;
}

TEST(OfflineDataset, RejectsMismatchedEmptyAndNanData) {
  const Transitions data = scriptedDataset(2);
  const DatasetReadReport report;
  try {
    prepareOfflineData(data, report, "d.hdf5", "hopper", 11, 3, {});
    FAIL() << "dims mismatch accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("d.hdf5: observations x actions are 2 x 2 wide, env hopper has 11 x 3"),
              std::string::npos)
        << e.what();
  }
  Transitions empty = data;
  empty.observations.resize(0, 2);
  EXPECT_THROW(prepareOfflineData(empty, report, "d.hdf5", "point", 2, 2, {}), Error);
  Transitions nan = data;
  nan.rewards(7) = std::numeric_limits<float>::quiet_NaN();
  try {
    prepareOfflineData(nan, report, "d.hdf5", "point", 2, 2, {});
    FAIL() << "NaN reward accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'rewards' holds NaN or inf at row 7"), std::string::npos) << e.what();
  }
}

TEST(OfflineDataset, DiscardDropsRowsWithMissingActionsOnlyWhenAsked) {
  Transitions data = scriptedDataset(2);
  data.action_mask(3, 1) = 0;
  data.action_mask(10, 0) = 0;
  const DatasetReadReport report;
  EXPECT_EQ(prepareOfflineData(data, report, "d", "point", 2, 2, {}).transitions.rows(), data.rows());
  OfflineDataOptions discard;
  discard.drop_incomplete_actions = true;
  const OfflineData kept = prepareOfflineData(data, report, "d", "point", 2, 2, discard);
  EXPECT_EQ(kept.rows_incomplete_dropped, 2);
  EXPECT_EQ(kept.transitions.rows(), data.rows() - 2);
  EXPECT_TRUE((kept.transitions.action_mask.array() == 1).all());
  data.action_mask.setZero();
  EXPECT_THROW(prepareOfflineData(data, report, "d", "point", 2, 2, discard), Error);
}

TEST(OfflineDataset, DropsTheUnknownLastNextStateOfDerivedFiles) {
  Transitions data = scriptedDataset(2);
  data.timeouts(data.rows() - 1) = 0;  // the file stops mid-episode
  DatasetReadReport derived;
  derived.derived_next_observations = true;
  EXPECT_EQ(prepareOfflineData(data, derived, "d", "point", 2, 2, {}).rows_unknown_next, 1);
  EXPECT_EQ(prepareOfflineData(data, DatasetReadReport{}, "d", "point", 2, 2, {}).rows_unknown_next, 0);
}

TEST(OfflineDataset, NormalisesStatesAndScalesRewardsByTheEpisodeReturnRange) {
  Transitions data = scriptedDataset(3);
  OfflineDataOptions options;
  options.scale_rewards = true;
  const OfflineData prepared = prepareOfflineData(data, DatasetReadReport{}, "d", "point", 2, 2, options);
  // mean 0 and std 1 - 1e-3 / (std + 1e-3) after (s - mean) / (std + 1e-3)
  EXPECT_NEAR(prepared.transitions.observations.col(0).mean(), 0.0f, 1e-5f);
  EXPECT_NEAR(prepared.normalizer.mean(0), data.observations.col(0).mean(), 1e-5f);
  double returns[3] = {0, 0, 0};
  for (Eigen::Index i = 0; i < data.rows(); ++i) returns[i / PointEnv::kSteps] += data.rewards(i);
  const double range = *std::max_element(returns, returns + 3) - *std::min_element(returns, returns + 3);
  EXPECT_NEAR(prepared.reward_scale, 1000.0 / range, 1e-3 * prepared.reward_scale);
  EXPECT_NEAR(prepared.transitions.rewards(4), data.rewards(4) * prepared.reward_scale, 1e-4f);
  Transitions one = scriptedDataset(1);
  EXPECT_THROW(episodeReturnRewardScale(one, "one.hdf5"), Error);
}

// Checkpoint after `updatesBefore` updates, restore into a fresh agent, and both continue identically: the
// same weights and the same reported losses.
template <class Learner, class Config>
void expectCheckpointResumesExactly(const Config& config, int updatesBefore = 3) {
  const Transitions data = scriptedDataset(4);
  ReplayBuffer buffer(data, 3);
  TransitionBatch batch;
  Learner original(2, 2, 64, config, 1);
  for (int i = 0; i < updatesBefore; ++i) {
    buffer.sample(64, batch);
    original.update(batch);
  }
  ModelState state;
  original.saveCheckpoint(state);
  Learner restored(2, 2, 64, config, 99);
  restored.loadCheckpoint(state);
  EXPECT_EQ(restored.updates(), updatesBefore);
  buffer.sample(64, batch);
  original.update(batch);
  restored.update(batch);
  EXPECT_EQ(restored.lastMetrics(), original.lastMetrics());
  ModelState a, b;
  original.saveNetworks(a);
  restored.saveNetworks(b);
  for (const auto& [name, values] : a.arrays) EXPECT_EQ(values, b.arrays.at(name)) << name;
}

TEST(OfflineLearners, CheckpointsResumeExactly) {
  Td3BcConfig td3;
  td3.hidden = 32;
  expectCheckpointResumesExactly<Td3Bc>(td3);
  // the update after the checkpoint has no actor step (policy_freq 2): its actor loss is the checkpoint's
  expectCheckpointResumesExactly<Td3Bc>(td3, 2);
  IqlConfig iql;
  iql.hidden = 32;
  expectCheckpointResumesExactly<Iql>(iql);
}

// With two threads the independent halves of an update run on both cores (nn::runPair); the networks
// must come out with the same bits as on one thread, at the real shapes (256 wide, batch 256).
template <class Learner, class Config>
void expectThreadCountChangesNoBit(Config config) {
  config.hidden = 256;
  const Transitions data = scriptedDataset(8);
  ModelState results[2];
  const int saved = openblas_get_num_threads();
  for (int threads : {1, 2}) {
    openblas_set_num_threads(threads);
    ReplayBuffer buffer(data, 3);
    TransitionBatch batch;
    Learner learner(2, 2, 256, config, 1);
    for (int i = 0; i < 6; ++i) {
      buffer.sample(256, batch);
      learner.update(batch);
    }
    learner.saveNetworks(results[threads - 1]);
  }
  openblas_set_num_threads(saved);
  ASSERT_FALSE(results[0].arrays.empty());
  for (const auto& [name, values] : results[0].arrays) EXPECT_EQ(values, results[1].arrays.at(name)) << name;
}

TEST(OfflineLearners, TwoThreadsGiveTheSameBitsAsOne) {
  expectThreadCountChangesNoBit<Td3Bc>(Td3BcConfig{});
  expectThreadCountChangesNoBit<Iql>(IqlConfig{});
}

TEST(OfflineLearners, UpdatesAllocateNothing) {
  const Transitions data = scriptedDataset(4);
  ReplayBuffer buffer(data, 3);
  TransitionBatch batch;
  Td3Bc td3bc(2, 2, 64, Td3BcConfig{}, 1);
  Iql iql(2, 2, 64, IqlConfig{}, 1);
  for (int i = 0; i < 3; ++i) {  // first updates size the buffers
    buffer.sample(64, batch);
    td3bc.update(batch);
    iql.update(batch);
  }
  test::expectCounterSeesAllocations();
  const long allocations = test::allocationsDuring([&] {
    for (int i = 0; i < 4; ++i) {  // both critic-only and actor iterations of TD3+BC
      buffer.sample(64, batch);
      td3bc.update(batch);
      iql.update(batch);
    }
  });
  EXPECT_EQ(allocations, 0);
}

// Trains `agent` for `updates` on the scripted dataset and returns its evaluation return.
double trainAndEvaluate(Agent& agent, ReplayBuffer& buffer, int updates, int batchSize) {
  TransitionBatch batch;
  for (int i = 0; i < updates; ++i) {
    buffer.sample(batchSize, batch);
    agent.update(batch);
  }
  PointEnv env;
  return evaluatePolicy(env, agent.policy(), 10, 0).mean_return;
}

TEST(OfflineLearners, ShortRunsBeatARandomPolicy) {
  PointEnv env;
  RandomPolicy random;
  const double randomReturn = evaluatePolicy(env, random, 10, 0).mean_return;
  const Transitions data = scriptedDataset(40);
  const double dataReturn = data.rewards.cast<double>().sum() / 40.0;
  ASSERT_GT(dataReturn, randomReturn + 10.0) << "the scripted policy must be clearly better than random";

  const OfflineData td3Data = prepareOfflineData(data, DatasetReadReport{}, "scripted", "point", 2, 2, {});
  ReplayBuffer td3Buffer(td3Data.transitions, 1);
  Td3BcConfig td3;
  td3.hidden = 64;
  Td3Bc td3bc(2, 2, 128, td3, 1, td3Data.normalizer);
  const double td3Return = trainAndEvaluate(td3bc, td3Buffer, 1500, 128);

  OfflineDataOptions iqlOptions;
  iqlOptions.scale_rewards = true;
  const OfflineData iqlData = prepareOfflineData(data, DatasetReadReport{}, "scripted", "point", 2, 2, iqlOptions);
  ReplayBuffer iqlBuffer(iqlData.transitions, 1);
  IqlConfig iqlConfig;
  iqlConfig.hidden = 64;
  iqlConfig.max_steps = 1500;
  Iql iql(2, 2, 128, iqlConfig, 1, iqlData.normalizer);
  const double iqlReturn = trainAndEvaluate(iql, iqlBuffer, 1500, 128);

  std::printf("returns: random %.1f, dataset %.1f, TD3+BC %.1f, IQL %.1f\n", randomReturn, dataReturn, td3Return,
              iqlReturn);
  // at least half of the way from random to the behaviour policy
  const double halfway = 0.5 * (randomReturn + dataReturn);
  EXPECT_GT(td3Return, halfway);
  EXPECT_GT(iqlReturn, halfway);
}

}  // namespace
}  // namespace corimp
