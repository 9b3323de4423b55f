// The shared RL pieces: replay sampling and determinism, the evaluation protocol's seeds and exact
// mean, policy files round trip (with and without state normalisation).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "corimp/data/error.h"
#include "corimp/rl/evaluation.h"
#include "corimp/rl/policy_file.h"
#include "corimp/rl/replay_buffer.h"
#include "corimp/rl/tanh_gaussian_actor.h"

namespace corimp {
namespace {

VectorF filled(int size, float value) { return VectorF::Constant(size, value); }

TEST(ReplayBuffer, RingKeepsTheNewestAndSamplesOnlyStoredRows) {
  ReplayBuffer buffer(4, 2, 1, 7);
  for (int i = 0; i < 6; ++i) buffer.add(filled(2, i), filled(1, -i), 10.0f * i, filled(2, i + 1), i == 5);
  EXPECT_EQ(buffer.size(), 4);
  TransitionBatch batch;
  buffer.sample(500, batch);
  ASSERT_EQ(batch.rows(), 500);
  std::set<int> seen;
  for (int r = 0; r < 500; ++r) {
    const int i = static_cast<int>(batch.states(r, 0));
    seen.insert(i);
    EXPECT_GE(i, 2);  // rows 0 and 1 were overwritten
    EXPECT_EQ(batch.states(r, 1), i);
    EXPECT_EQ(batch.actions(r, 0), -i);
    EXPECT_EQ(batch.rewards(r), 10.0f * i);
    EXPECT_EQ(batch.next_states(r, 0), i + 1);
    EXPECT_EQ(batch.dones(r), i == 5 ? 1.0f : 0.0f);
  }
  EXPECT_EQ(seen.size(), 4u);  // uniform with replacement over 4 rows: 500 draws hit all of them
}

TEST(ReplayBuffer, SameSeedSameBatchesAndSaveLoadContinuesTheStream) {
  auto fill = [](ReplayBuffer& buffer) {
    for (int i = 0; i < 50; ++i) buffer.add(filled(3, i), filled(2, i), i, filled(3, i), false);
  };
  ReplayBuffer a(100, 3, 2, 42), b(100, 3, 2, 42), c(100, 3, 2, 43);
  fill(a);
  fill(b);
  fill(c);
  TransitionBatch ba, bb, bc;
  a.sample(32, ba);
  b.sample(32, bb);
  c.sample(32, bc);
  EXPECT_EQ(ba.states, bb.states);
  EXPECT_NE(ba.states, bc.states);

  ModelState saved;
  a.save(saved);
  ReplayBuffer restored(100, 3, 2, 0);
  restored.load(saved);
  EXPECT_EQ(restored.size(), 50);
  a.sample(32, ba);
  restored.sample(32, bb);
  EXPECT_EQ(ba.states, bb.states);
  ReplayBuffer tooSmall(10, 3, 2, 0);
  EXPECT_THROW(tooSmall.load(saved), Error);
}

TEST(ReplayBuffer, FromDatasetDropsTimeLimitCutsLikeQlearningDataset) {
  Transitions data;
  data.observations = MatrixF::Random(5, 2);
  data.actions = MatrixF::Random(5, 1);
  data.rewards = VectorF::LinSpaced(5, 0, 4);
  data.next_observations = MatrixF::Random(5, 2);
  data.terminals = FlagVector::Zero(5);
  data.timeouts = FlagVector::Zero(5);
  data.timeouts(1) = 1;                      // a time-limit cut: dropped
  data.terminals(3) = data.timeouts(3) = 1;  // a termination on the last step: kept, done
  ReplayBuffer buffer(data, 1);
  EXPECT_EQ(buffer.size(), 4);
  TransitionBatch batch;
  buffer.sample(200, batch);
  for (int r = 0; r < 200; ++r) {
    EXPECT_NE(batch.rewards(r), 1.0f);
    EXPECT_EQ(batch.dones(r), batch.rewards(r) == 3.0f ? 1.0f : 0.0f);
  }
}

/// Reward = the reset seed on each of 3 steps, so an episode's return is 3 * seed.
class SeedEchoEnv : public Env {
 public:
  std::string name() const override { return "echo"; }
  int observationDim() const override { return 2; }
  int actionDim() const override { return 1; }
  VectorF actionLow() const override { return filled(1, -1); }
  VectorF actionHigh() const override { return filled(1, 1); }
  VectorF reset(std::uint64_t seed) override {
    seed_ = seed;
    steps_ = 0;
    return filled(2, 0);
  }
  StepResult step(const VectorF&) override {
    StepResult result{filled(2, 0), static_cast<double>(seed_), false, ++steps_ == 3};
    return result;
  }

 private:
  std::uint64_t seed_ = 0;
  int steps_ = 0;
};

TEST(Evaluation, EpisodesUseSeedPlus100PlusEpisodeAndReportExactMean) {
  SeedEchoEnv env;
  TanhGaussianActor policy(2, 1, {8}, 0);
  const EvaluationResult result = evaluatePolicy(env, policy, 4, 7);
  // seeds 107, 108, 109, 110 -> returns 321, 324, 327, 330
  ASSERT_EQ(result.returns.size(), 4u);
  EXPECT_DOUBLE_EQ(result.returns[0], 321.0);
  EXPECT_DOUBLE_EQ(result.mean_return, 325.5);
  EXPECT_DOUBLE_EQ(result.std_return, std::sqrt(11.25));
  EXPECT_EQ(result.lengths, std::vector<int>(4, 3));
  EXPECT_FALSE(result.has_normalized);
  TanhGaussianActor wrongDims(3, 1, {8}, 0);
  EXPECT_THROW(evaluatePolicy(env, wrongDims, 1, 0), Error);
}

TEST(PolicyFile, RoundTripGivesTheSameActions) {
  const std::string path = (std::filesystem::temp_directory_path() / "corimp_policy_roundtrip.h5").string();
  TanhGaussianActor actor(5, 3, {16, 16}, 11);
  PolicyInfo info;
  info.algorithm = "sac";
  info.env = "hopper";
  info.training_step = 1234;
  info.notes["eval_return_mean"] = "10.5";
  savePolicyFile(path, actor, info);
  LoadedPolicy loaded = loadPolicyFile(path);
  EXPECT_EQ(loaded.info.algorithm, "sac");
  EXPECT_EQ(loaded.info.env, "hopper");
  EXPECT_EQ(loaded.info.training_step, 1234);
  EXPECT_EQ(loaded.info.observation_dim, 5);
  EXPECT_EQ(loaded.info.action_dim, 3);
  EXPECT_EQ(loaded.info.hidden_sizes, "16,16");
  EXPECT_EQ(loaded.info.notes.at("eval_return_mean"), "10.5");
  const VectorF observation = VectorF::Random(5);
  EXPECT_EQ(loaded.policy->act(observation, ActionMode::Deterministic),
            actor.act(observation, ActionMode::Deterministic));
  loaded.policy->seedNoise(3);
  actor.seedNoise(3);
  EXPECT_EQ(loaded.policy->act(observation, ActionMode::Stochastic), actor.act(observation, ActionMode::Stochastic));
  EXPECT_NO_THROW(checkPolicyFitsEnv(loaded, path, "hopper", 5, 3));
  EXPECT_THROW(checkPolicyFitsEnv(loaded, path, "hopper", 11, 3), Error);
  EXPECT_THROW(checkPolicyFitsEnv(loaded, path, "walker2d", 5, 3), Error);
  EXPECT_THROW(loadPolicyFile(path + ".missing"), Error);
}

TEST(PolicyFile, NormalizerIsAppliedBeforeTheActor) {
  const std::string path = (std::filesystem::temp_directory_path() / "corimp_policy_normalized.h5").string();
  TanhGaussianActor actor(2, 1, {8}, 1);
  PolicyInfo info;
  info.normalizer.mean = RowVectorF::Constant(2, 1.0f);
  info.normalizer.std = RowVectorF::Constant(2, 2.0f);
  savePolicyFile(path, actor, info);
  LoadedPolicy loaded = loadPolicyFile(path);
  ASSERT_FALSE(loaded.info.normalizer.empty());
  VectorF raw(2), normalized(2);
  raw << 3.0f, -1.0f;
  normalized << 1.0f, -1.0f;
  EXPECT_EQ(loaded.policy->act(raw, ActionMode::Deterministic), actor.act(normalized, ActionMode::Deterministic));
}

TEST(StateNormalizer, FitsPopulationStdPlusEpsilon) {
  MatrixF states(4, 1);
  states << 1, 2, 3, 4;
  const StateNormalizer normalizer = StateNormalizer::fit(states);
  EXPECT_FLOAT_EQ(normalizer.mean(0), 2.5f);
  EXPECT_FLOAT_EQ(normalizer.std(0), std::sqrt(1.25f) + 1e-3f);
}

}  // namespace
}  // namespace corimp
