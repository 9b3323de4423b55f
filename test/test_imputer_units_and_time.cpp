// What a real robot's log asks of the imputers: its own units (an affine change of one dim scales that
// dim's error and leaves the others'), bounds only where known, the temporal baselines (hold-last,
// interpolation) within episodes, corimp_seq beating interpolation on smooth signals that the other
// channels explain, rows CORIMP cannot fill left to a counted fallback, and a truth that is itself
// missing left out of the score.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "corimp/data/error.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/imputer_training.h"
#include "corimp/impute/sequence_corimp_imputer.h"
#include "corimp/metrics/rmse.h"
#include "corimp/missing/mask_generator.h"

namespace corimp {
namespace {

/// A smooth 4-joint "robot": torques follow a slow random walk shared through a mixing matrix, so a dim's
/// change between two steps is told by the others' changes; the context (the state) is another mix of the
/// same walk. Episodes of 200 steps.
struct Log {
  Transitions data;
  Episodes episodes;
};

Log smoothLog(Eigen::Index rows, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  Log log;
  Transitions& d = log.data;
  d.actions.resize(rows, 4);
  d.observations.resize(rows, 3);
  d.next_observations.resize(rows, 3);
  d.rewards = VectorF::Zero(rows);
  d.terminals = FlagVector::Zero(rows);
  d.timeouts = FlagVector::Zero(rows);
  float z[3] = {0, 0, 0}, velocity[3] = {0, 0, 0};
  for (Eigen::Index i = 0; i < rows; ++i) {
    if (i % 200 == 0) log.episodes.starts.push_back(i);
    if (i % 200 == 199) d.timeouts[i] = 1;
    for (int k = 0; k < 3; ++k) {
      velocity[k] = 0.9f * velocity[k] + 0.1f * normal(rng);
      z[k] += velocity[k];
    }
    d.actions.row(i) << z[0] + 0.5f * z[1], z[1] - z[2], 0.7f * z[0] + z[2], z[2] + 0.01f * normal(rng);
    d.observations.row(i) << z[0], z[1], z[2];
  }
  d.next_observations = d.observations;
  d.action_mask = ActionMask::Ones(rows, 4);
  return log;
}

ActionMask blockMask(Eigen::Index rows, std::vector<int> dims, double rate, std::uint64_t seed) {
  MissingSpec spec;
  spec.pattern = MissingPattern::Block;
  spec.dim_list = std::move(dims);
  spec.rate = rate;
  spec.seed = seed;
  return generateMask(spec, rows, 4);
}

MatrixF hidden(const MatrixF& truth, const ActionMask& mask) { return (mask.array() == 0).select(0.0f, truth); }

ImputerSettings small() {
  ImputerSettings s;
  s.hidden = 64;
  s.context_hidden = 64;
  s.batch = 64;
  s.lr = 1e-3f;
  s.patience = 10;
  s.max_epochs = 150;
  s.seed = 1;
  return s;
}

RmseReport repairRmse(const std::string& method, const Log& log, const ActionMask& mask,
                      const ImputerSettings& settings = small()) {
  auto imputer = makeImputer(method, settings);
  const MatrixF gappy = hidden(log.data.actions, mask);
  imputer->fit(gappy, mask, log.data.observations, log.episodes);
  return missingRmse(imputer->imputeEpisodes(gappy, mask, log.data.observations, log.episodes), log.data.actions, mask);
}

TEST(ImputerUnits, AnAffineChangeOfOneDimScalesOnlyThatDimsError) {
  const Log log = smoothLog(2000);
  const ActionMask mask = blockMask(2000, {1, 2}, 0.4, 7);
  Log scaled = log;
  const float a = 40.0f, b = -48.0f;  // a Franka's joint 2: tens of Nm around -48
  scaled.data.actions.col(2) = (a * log.data.actions.col(2).array() + b).matrix();
  ImputerSettings ridge = small();
  ridge.sequence_model = "ridge";
  for (const auto& [method, settings] :
       {std::pair<const char*, ImputerSettings>{"corimp", small()}, {"corimp_ctx", small()}, {"corimp_seq", ridge}}) {
    SCOPED_TRACE(method);
    const RmseReport plain = repairRmse(method, log, mask, settings),
                     affine = repairRmse(method, scaled, mask, settings);
    std::printf("%s: dim 1 %.4f -> %.4f, dim 2 %.4f -> %.4f (x%.1f)\n", method, plain.per_dim[1], affine.per_dim[1],
                plain.per_dim[2], affine.per_dim[2], affine.per_dim[2] / plain.per_dim[2]);
    EXPECT_NEAR(affine.per_dim[2] / plain.per_dim[2], a, 0.05 * a);
    EXPECT_NEAR(affine.per_dim[1], plain.per_dim[1], 0.05 * plain.per_dim[1]);
  }
}

TEST(ImputerUnits, BoundsComeFromTheDataAndADataContradictingBoundIsAnError) {
  Transitions data = smoothLog(300).data;
  EXPECT_FALSE(datasetActionBounds(data, NAN, NAN).known()) << "a robot log without limits: nothing is clamped";
  data.metadata["env"] = "hopper";
  ActionBounds bounds = datasetActionBounds(data, NAN, NAN);
  ASSERT_TRUE(bounds.known());
  EXPECT_EQ(bounds.lowOf(3), -1.0f);
  data.metadata["action_low"] = "-87,-87,-87,-12";
  data.metadata["action_high"] = "87,87,87,12";
  bounds = datasetActionBounds(data, NAN, NAN);
  EXPECT_EQ(bounds.lowOf(3), -12.0f) << "the converter's effort limits before the env's space";
  EXPECT_EQ(datasetActionBounds(data, -5, 5).highOf(0), 5.0f) << "the flags before both";
  EXPECT_THROW(datasetActionBounds(data, -5, NAN), Error);

  // The walk leaves [-1, 1]: a fit clamped there would be silently wrong, so it is refused.
  ImputerSettings settings = small();
  settings.bounds = {{-1.0f}, {1.0f}, "--action-low/--action-high"};
  const ActionMask mask = blockMask(300, {1}, 0.3, 1);
  for (const char* method : {"corimp", "corimp_ctx", "corimp_seq"}) {
    auto imputer = makeImputer(method, settings);
    try {
      imputer->fit(data.actions, mask, data.observations);
      ADD_FAILURE() << method << " fitted with bounds the data leaves";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("outside the bounds"), std::string::npos) << e.what();
    }
  }
}

TEST(TimeBaselines, HoldAndInterpolateWithinEpisodes) {
  MatrixF actions(6, 1);
  actions << 1, 0, 0, 4, 0, 9;
  ActionMask mask(6, 1);
  mask << 1, 0, 0, 1, 0, 1;
  const Episodes episodes{{0, 4}};  // rows 0-3 and 4-5
  for (const char* method : {"hold_last", "interpolate"}) {
    auto imputer = makeImputer(method);
    imputer->fit(actions, mask, MatrixF(), episodes);
    const MatrixF out = imputer->imputeEpisodes(actions, mask, MatrixF(), episodes);
    if (std::string(method) == "hold_last") {
      EXPECT_EQ(out(1, 0), 1.0f);
      EXPECT_EQ(out(2, 0), 1.0f);
    } else {
      EXPECT_FLOAT_EQ(out(1, 0), 2.0f);
      EXPECT_FLOAT_EQ(out(2, 0), 3.0f);
    }
    EXPECT_EQ(out(4, 0), 9.0f) << method << ": a leading gap takes the next value, never the last episode's";
  }
}

TEST(SequenceCorimp, BeatsInterpolationWhereTheOtherChannelsTellTheGap) {
  const Log log = smoothLog(3000);
  const ActionMask mask = blockMask(3000, {0, 1}, 0.5, 2);
  const RmseReport line = repairRmse("interpolate", log, mask), hold = repairRmse("hold_last", log, mask);
  const RmseReport learned = repairRmse("corimp_seq", log, mask);
  ImputerSettings causal = small();
  causal.time_view = "past";
  const RmseReport past = repairRmse("corimp_seq", log, mask, causal);
  std::printf("interpolate %.4f, corimp_seq %.4f; hold_last %.4f, corimp_seq past only %.4f\n", line.overall,
              learned.overall, hold.overall, past.overall);
  EXPECT_LT(learned.overall, 0.5 * line.overall);
  EXPECT_LT(past.overall, 0.5 * hold.overall);

  // The ridge map: these torques are linear mixes of one walk, so a linear map of the changes tells the gap too.
  ImputerSettings ridge = small();
  ridge.sequence_model = "ridge";
  const RmseReport ridgeBoth = repairRmse("corimp_seq", log, mask, ridge);
  ridge.time_view = "past";
  const RmseReport ridgePast = repairRmse("corimp_seq", log, mask, ridge);
  std::printf("ridge: %.4f (both), %.4f (past only)\n", ridgeBoth.overall, ridgePast.overall);
  EXPECT_LT(ridgeBoth.overall, 0.5 * line.overall);
  EXPECT_LT(ridgePast.overall, 0.5 * hold.overall);
}

class SequenceModels : public ::testing::TestWithParam<const char*> {};

TEST_P(SequenceModels, TheWindowPathRepairsTheLastRowAsTheOfflinePathDoes) {
  const Log log = smoothLog(1000);
  const ActionMask mask = blockMask(1000, {0, 1}, 0.4, 4);
  ImputerSettings causal = small();
  causal.time_view = "past";
  causal.sequence_model = GetParam();
  auto imputer = makeImputer("corimp_seq", causal);
  const MatrixF gappy = hidden(log.data.actions, mask);
  imputer->fit(gappy, mask, log.data.observations, log.episodes);
  const auto& seq = dynamic_cast<const SequenceCorimpImputer&>(*imputer);
  const MatrixF offline = imputer->imputeEpisodes(gappy, mask, log.data.observations, log.episodes);
  // Row 150 of episode 0 from a window of its last 64 rows (gaps there are short, so no neighbour is older).
  const Eigen::Index row = 150, window = 64;
  MatrixF actions = gappy.middleRows(row - window + 1, window);
  seq.imputeInWindow(actions, mask.middleRows(row - window + 1, window),
                     log.data.observations.middleRows(row - window + 1, window), window - 1);
  for (Eigen::Index j = 0; j < 4; ++j) EXPECT_FLOAT_EQ(actions(window - 1, j), offline(row, j)) << "dim " << j;

  // Saved and loaded, the same answers.
  auto reloaded = makeImputer("corimp_seq");
  reloaded->load(imputer->save());
  EXPECT_TRUE(reloaded->imputeEpisodes(gappy, mask, log.data.observations, log.episodes).cwiseEqual(offline).all());
  EXPECT_EQ(imputer->save().attribute("sequence_model"), GetParam());
}

INSTANTIATE_TEST_SUITE_P(MlpAndRidge, SequenceModels, ::testing::Values("mlp", "ridge"));

TEST(RepairFallback, RowsCorimpCannotFillGoToInterpolationAndAreCounted) {
  Log log = smoothLog(1200);
  ActionMask mask = blockMask(1200, {1, 2}, 0.3, 5);
  for (Eigen::Index i = 100; i < 110; ++i) mask.row(i).setZero();  // the log's own gap: nothing observed
  log.data.actions = hidden(log.data.actions, mask);
  log.data.action_mask = mask;
  ImputerSettings settings = small();
  auto corimp = makeImputer("corimp", settings);
  corimp->fit(log.data.actions, mask, MatrixF(1200, 0));  // C_available = {0, 3}, despite rows 100-109
  RepairFallback fallback;
  const Transitions repaired = repairedDataset(log.data, *corimp, MatrixF(1200, 0), "test", &fallback);
  EXPECT_EQ(fallback.rows, 10);
  EXPECT_EQ(fallback.method, "interpolate");
  EXPECT_NE(repaired.metadata.at("imputed_fallback").find("10 rows"), std::string::npos);
  EXPECT_TRUE(repaired.actions.allFinite());
}

TEST(RepairFallback, EveryMethodRepairsALogWithGapsOfItsOwn) {
  // A real log's own gaps: rows where every channel is stale. No method may fail on them (impute_dataset --method all).
  Log log = smoothLog(600);
  ActionMask mask = blockMask(600, {1, 2}, 0.3, 8);
  for (Eigen::Index i = 300; i < 312; ++i) mask.row(i).setZero();
  log.data.actions = hidden(log.data.actions, mask);
  log.data.action_mask = mask;
  for (const std::string& method : imputerMethods()) {
    SCOPED_TRACE(method);
    auto imputer = makeImputer(method, small());
    imputer->fit(log.data.actions, mask, log.data.observations, log.episodes);
    const Transitions repaired = repairedDataset(log.data, *imputer, log.data.observations, "test");
    EXPECT_TRUE(repaired.actions.allFinite());
    if (method != "zero") {
      EXPECT_NE(repaired.actions.row(305).cwiseAbs().maxCoeff(), 0.0f) << "a gap row left at 0.0";
    }
  }
}

TEST(MissingRmse, LeavesOutEntriesWhoseTruthIsUnknown) {
  MatrixF truth(3, 2), imputed(3, 2);
  truth << 1, 2, 0, 4, 5, 6;  // (1, 0) was itself missing in the truth file, stored as 0.0
  imputed << 1, 3, 9, 4, 5, 6;
  ActionMask mask(3, 2), truthObserved(3, 2);
  mask << 1, 0, 0, 1, 1, 1;
  truthObserved << 1, 1, 0, 1, 1, 1;
  const RmseReport scored = missingRmse(imputed, truth, mask, truthObserved);
  EXPECT_DOUBLE_EQ(scored.overall, 1.0);
  EXPECT_EQ(scored.unknown_truth, 1);
  EXPECT_DOUBLE_EQ(missingRmse(imputed, truth, mask).overall, std::sqrt((1.0 + 81.0) / 2.0));
}

}  // namespace
}  // namespace corimp
