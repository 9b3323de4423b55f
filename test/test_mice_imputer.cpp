// MiceImputer: scikit-learn's IterativeImputer docstring example, fit_transform equivalence, model
// round trip and bad input. The scikit-learn cross-check on generated data is check_mice_knn_sklearn.py.
#include <gtest/gtest.h>

#include "corimp/data/error.h"
#include "corimp/impute/mice_imputer.h"

namespace corimp {
namespace {

// Missing entries hold 0 (the project's convention); the mask is the truth.
void docstringFitData(MatrixF& actions, ActionMask& mask) {
  actions.resize(3, 3);
  actions << 7, 2, 3, 4, 0, 6, 10, 5, 9;
  mask.resize(3, 3);
  mask << 1, 1, 1, 1, 0, 1, 1, 1, 1;
}

TEST(MiceImputer, MatchesScikitLearnDocstringExample) {
  MatrixF fit_actions;
  ActionMask fit_mask;
  docstringFitData(fit_actions, fit_mask);
  MiceImputer mice;
  mice.fit(fit_actions, fit_mask, MatrixF());
  EXPECT_EQ(mice.rounds(), 2);  // sklearn's nIter_: the tolerance is reached in round 2

  MatrixF actions(3, 3);
  actions << 0, 2, 3, 4, 0, 6, 10, 0, 9;
  ActionMask mask(3, 3);
  mask << 0, 1, 1, 1, 0, 1, 1, 0, 1;
  const MatrixF imputed = mice.impute(actions, mask, MatrixF());
  // Values printed by scikit-learn 1.2.1 transform(); float32 output.
  EXPECT_NEAR(imputed(0, 0), 6.958476228962, 1e-5);
  EXPECT_NEAR(imputed(1, 1), 2.600000399996, 1e-5);
  EXPECT_NEAR(imputed(2, 1), 4.99999933334, 1e-5);
  EXPECT_EQ(imputed(0, 1), 2.0f);
  EXPECT_EQ(imputed(2, 2), 9.0f);
}

TEST(MiceImputer, ImputingTheFitDataGivesFitTransform) {
  MatrixF actions;
  ActionMask mask;
  docstringFitData(actions, mask);
  MiceImputer mice;
  mice.fit(actions, mask, MatrixF());
  const MatrixF imputed = mice.impute(actions, mask, MatrixF());
  EXPECT_NEAR(imputed(1, 1), 2.600000399996, 1e-5);
  EXPECT_EQ(imputed(0, 0), 7.0f);
}

TEST(MiceImputer, SavedModelReloadsToIdenticalPredictions) {
  MatrixF actions = MatrixF::Random(200, 4);
  actions.col(3) = 0.5f * actions.col(0) - 0.25f * actions.col(1);
  ActionMask mask = ActionMask::Ones(200, 4);
  for (int r = 0; r < 200; r += 3) mask(r, 3) = 0;
  for (int r = 1; r < 200; r += 5) mask(r, 1) = 0;
  MiceImputer mice;
  mice.fit(actions, mask, MatrixF());
  MiceImputer reloaded;
  reloaded.load(mice.save());
  EXPECT_EQ(reloaded.rounds(), mice.rounds());
  const MatrixF expected = mice.impute(actions, mask, MatrixF());
  const MatrixF got = reloaded.impute(actions, mask, MatrixF());
  EXPECT_EQ((expected - got).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(MiceImputer, RejectsColumnWithoutObservedValue) {
  MatrixF actions = MatrixF::Zero(4, 2);
  ActionMask mask(4, 2);
  mask << 1, 0, 1, 0, 1, 0, 1, 0;
  MiceImputer mice;
  EXPECT_THROW(mice.fit(actions, mask, MatrixF()), Error);
}

TEST(MiceImputer, RejectsDataOfOtherWidthThanTheModel) {
  MatrixF actions;
  ActionMask mask;
  docstringFitData(actions, mask);
  MiceImputer mice;
  mice.fit(actions, mask, MatrixF());
  MiceImputer reloaded;
  reloaded.load(mice.save());
  EXPECT_THROW(reloaded.impute(MatrixF::Zero(2, 4), ActionMask::Ones(2, 4), MatrixF()), Error);
  EXPECT_THROW(reloaded.impute(MatrixF::Zero(2, 3), ActionMask::Ones(2, 2), MatrixF()), Error);

  ModelState broken = mice.save();
  broken.arrays["step_coefficients_hi"] = MatrixF::Zero(1, 7);
  EXPECT_THROW(reloaded.load(broken), Error);
  ModelState other = mice.save();
  other.attributes["method"] = "knn";
  EXPECT_THROW(reloaded.load(other), Error);
}

TEST(MiceImputer, RefusesToImputeBeforeFit) {
  MiceImputer mice;
  EXPECT_THROW(mice.impute(MatrixF::Zero(1, 2), ActionMask::Ones(1, 2), MatrixF()), Error);
}

}  // namespace
}  // namespace corimp
