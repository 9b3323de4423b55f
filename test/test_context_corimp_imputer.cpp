// CORIMP with context: uses the state transition when the actions alone cannot tell, serves any
// missing set with one model, and its real-time row path agrees with the batch path; with a transition
// context, s' - s as well lets it read the step the action caused.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "corimp/data/error.h"
#include "corimp/data/model_file.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/imputer_training.h"
#include "corimp/metrics/rmse.h"
#include "corimp/missing/mask_generator.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

/// Actions that are independent of each other but determined by the context (like inverse
/// dynamics: the transition (s, s') tells which torque was applied).
struct Problem {
  MatrixF truth, context;
};

Problem contextDeterminedActions(Eigen::Index rows, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  Problem p{MatrixF(rows, 4), MatrixF(rows, 6)};
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (int k = 0; k < 6; ++k) p.context(i, k) = 5.0f * normal(rng);  // unstandardised scale
    for (int j = 0; j < 4; ++j)
      p.truth(i, j) = std::tanh(0.1f * (p.context(i, j) - p.context(i, j + 2)) + 0.05f * normal(rng));
  }
  return p;
}

ImputerSettings smallOptions() {
  ImputerSettings o;
  o.context_hidden = 64;
  o.hidden = 64;
  o.batch = 256;
  o.patience = 5;
  o.max_epochs = 60;
  o.lr = 1e-3f;
  o.seed = 1;
  return o;
}

TEST(ContextCorimpImputer, UsesTheContextWhereCorimpCannot) {
  const Problem p = contextDeterminedActions(6000);
  MissingSpec spec;
  spec.dim_list = {1, 2};
  spec.rate = 0.5;
  const ActionMask mask = generateMask(spec, p.truth.rows(), 4);
  const MatrixF gappy = (mask.array() == 0).select(0.0f, p.truth);

  ContextCorimpImputer context(contextCorimpConfig(smallOptions()));
  context.fit(gappy, mask, p.context);
  CorimpImputer corimp(corimpConfig(smallOptions()));
  corimp.fit(gappy, mask, p.context);
  const double with_context = missingRmse(context.impute(gappy, mask, p.context), p.truth, mask).overall;
  const double without = missingRmse(corimp.impute(gappy, mask, p.context), p.truth, mask).overall;
  std::printf("rmse over missing entries: corimp_ctx %.4f (%d epochs), corimp %.4f (%d epochs)\n", with_context,
              context.trainingReport().epochs, without, corimp.trainingReport().epochs);
  EXPECT_LT(with_context, 0.5 * without);
  EXPECT_NEAR(context.trainingReport().test_rmse, with_context, 0.05);
  EXPECT_EQ(context.trainingReport().mask_patterns, 1);
}

TEST(ContextCorimpImputer, OneModelServesEveryMissingSetAndTheRowPathAgrees) {
  const Problem p = contextDeterminedActions(3000);
  MissingSpec spec;
  spec.pattern = MissingPattern::Entry;
  spec.dim_count = 4;  // every dim may go missing, in any combination
  spec.rate = 0.3;
  const ActionMask mask = generateMask(spec, p.truth.rows(), 4);
  const MatrixF gappy = (mask.array() == 0).select(0.0f, p.truth);
  ContextCorimpImputer imputer(contextCorimpConfig(smallOptions()));
  imputer.fit(gappy, mask, p.context);
  EXPECT_GT(imputer.trainingReport().mask_patterns, 10);
  const MatrixF batch = imputer.impute(gappy, mask, p.context);
  EXPECT_LT(missingRmse(batch, p.truth, mask).overall, 0.15);
  for (Eigen::Index i = 0; i < 200; ++i) {
    RowVectorF row = gappy.row(i);
    const RowMask observed = mask.row(i);
    imputer.imputeRow(row, observed, p.context.row(i));
    for (int j = 0; j < 4; ++j) {
      if (mask(i, j))
        EXPECT_EQ(row[j], gappy(i, j)) << "observed entries pass through";
      else
        EXPECT_NEAR(row[j], batch(i, j), 1e-6);
    }
  }
}

TEST(ContextCorimpImputer, ReloadsToIdenticalAnswersAndChecksTheContextWidth) {
  const std::string dir = test::scratchDir("context_corimp");
  const Problem p = contextDeterminedActions(800);
  MissingSpec spec;
  spec.dim_list = {0};
  spec.rate = 0.4;
  const ActionMask mask = generateMask(spec, p.truth.rows(), 4);
  ImputerSettings options = smallOptions();
  options.max_epochs = 3;
  auto imputer = makeImputer("corimp_ctx", options);
  imputer->fit(p.truth, mask, p.context);
  saveImputer(*imputer, dir + "/ctx.h5");
  auto loaded = loadImputer(dir + "/ctx.h5");
  EXPECT_EQ(loaded->impute(p.truth, mask, p.context), imputer->impute(p.truth, mask, p.context));
  EXPECT_EQ(loaded->save().attributes, imputer->save().attributes) << "load restores every attribute save writes";
  EXPECT_THROW(loaded->impute(p.truth, mask, MatrixF::Zero(p.truth.rows(), 5)), Error);
  EXPECT_THROW(imputer->fit(p.truth, ActionMask::Ones(800, 4), p.context), Error) << "nothing missing";
}

/// A transition (s, s') whose step s' - s is what the action caused (s' = s + 0.05 a), against states spread
/// 100x wider: standardised apart, s and s' each hide that step in their own scale.
Problem transitionDeterminedActions(Eigen::Index rows) {
  std::mt19937 rng(5);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> action(-1.0f, 1.0f);
  Problem p{MatrixF(rows, 3), MatrixF(rows, 6)};
  for (Eigen::Index i = 0; i < rows; ++i)
    for (int j = 0; j < 3; ++j) {
      p.truth(i, j) = action(rng);
      p.context(i, j) = 5.0f * normal(rng);
      p.context(i, 3 + j) = p.context(i, j) + 0.05f * p.truth(i, j);
    }
  return p;
}

TEST(ContextCorimpImputer, TransitionDeltasShowTheStepTheActionCaused) {
  const Problem p = transitionDeterminedActions(4000);
  MissingSpec spec;
  spec.dim_list = {0, 1};
  spec.rate = 0.5;
  const ActionMask mask = generateMask(spec, p.truth.rows(), 3);
  const MatrixF gappy = (mask.array() == 0).select(0.0f, p.truth);
  double rmse[2];
  for (const bool deltas : {false, true}) {
    ContextCorimpConfig config = contextCorimpConfig(smallOptions());
    config.transition_deltas = deltas;
    ContextCorimpImputer imputer(config);
    imputer.fit(gappy, mask, p.context);
    rmse[deltas] = missingRmse(imputer.impute(gappy, mask, p.context), p.truth, mask).overall;
    EXPECT_EQ(imputer.contextDim(), 6) << "the context callers give, whatever the network sees";
  }
  std::printf("rmse over missing entries: (s, s') %.4f, with s' - s %.4f\n", rmse[0], rmse[1]);
  EXPECT_LT(rmse[1], 0.5 * rmse[0]);
  EXPECT_LT(rmse[1], 0.1);

  ContextCorimpConfig odd = contextCorimpConfig(smallOptions());
  odd.transition_deltas = true;
  EXPECT_THROW(ContextCorimpImputer(odd).fit(gappy, mask, p.context.leftCols(5)), Error) << "no (s, s') halves";
}

TEST(ContextCorimpImputer, AModelWithTransitionDeltasReloads) {
  const std::string dir = test::scratchDir("context_corimp_deltas");
  const Problem p = transitionDeterminedActions(800);
  MissingSpec spec;
  spec.dim_list = {0};
  spec.rate = 0.4;
  const ActionMask mask = generateMask(spec, p.truth.rows(), 3);
  ImputerSettings options = settingsForContext(toolImputerSettings(), "transition");
  options.context_hidden = 32;
  options.max_epochs = 3;
  auto imputer = makeImputer("corimp_ctx", options);
  imputer->fit(p.truth, mask, p.context);
  saveImputer(*imputer, dir + "/ctx.h5");
  const ModelState state = readModelFile(dir + "/ctx.h5");
  EXPECT_EQ(state.number("context_dim"), 6.0);
  EXPECT_EQ(state.array("context_mean").cols(), 9) << "s, s' and s' - s";
  auto loaded = loadImputer(dir + "/ctx.h5");
  EXPECT_EQ(loaded->impute(p.truth, mask, p.context), imputer->impute(p.truth, mask, p.context));
  EXPECT_EQ(loaded->save().attributes, imputer->save().attributes);
  EXPECT_FALSE(settingsForContext(toolImputerSettings(), "state").transition_deltas) << "a state has no halves";
}

}  // namespace
}  // namespace corimp
