// KnnImputer: scikit-learn's KNNImputer docstring example, the NaN-distance donor rule, the mean
// fallback, model round trip and bad input. The cross-check on generated data is check_mice_knn_sklearn.py.
#include <gtest/gtest.h>

#include "corimp/data/error.h"
#include "corimp/impute/knn_imputer.h"

namespace corimp {
namespace {

TEST(KnnImputer, MatchesScikitLearnDocstringExample) {
  MatrixF actions(4, 3);
  actions << 1, 2, 0, 3, 4, 3, 0, 6, 5, 8, 8, 7;
  ActionMask mask(4, 3);
  mask << 1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 1, 1;
  KnnImputer knn(2);
  knn.fit(actions, mask, MatrixF());
  const MatrixF imputed = knn.impute(actions, mask, MatrixF());
  MatrixF expected(4, 3);
  expected << 1, 2, 4, 3, 4, 3, 5.5, 6, 5, 8, 8, 7;
  EXPECT_EQ((imputed - expected).cwiseAbs().maxCoeff(), 0.0f);
}

// Donor [1, -] shares no coordinate with receiver [-, 2]: its distance is NaN and it must not be
// averaged in even though fewer than k finite-distance donors exist (sklearn #29135).
TEST(KnnImputer, IgnoresDonorsWithoutSharedCoordinate) {
  MatrixF fit_actions(2, 2);
  fit_actions << 1, 0, 3, 4;
  ActionMask fit_mask(2, 2);
  fit_mask << 1, 0, 1, 1;
  KnnImputer knn(5);
  knn.fit(fit_actions, fit_mask, MatrixF());
  MatrixF actions(1, 2);
  actions << 0, 2;
  ActionMask mask(1, 2);
  mask << 0, 1;
  EXPECT_EQ(knn.impute(actions, mask, MatrixF())(0, 0), 3.0f);
}

TEST(KnnImputer, FallsBackToColumnMeanWithoutAnyFiniteDistance) {
  MatrixF fit_actions(3, 2);
  fit_actions << 1, 0, 5, 0, 0, 7;
  ActionMask fit_mask(3, 2);
  fit_mask << 1, 0, 1, 0, 0, 1;
  KnnImputer knn(5);
  knn.fit(fit_actions, fit_mask, MatrixF());
  MatrixF actions(1, 2);
  actions << 0, 2;
  ActionMask mask(1, 2);
  mask << 0, 1;
  EXPECT_EQ(knn.impute(actions, mask, MatrixF())(0, 0), 3.0f);
}

TEST(KnnImputer, SavedModelReloadsToIdenticalPredictions) {
  const MatrixF actions = MatrixF::Random(300, 4);
  ActionMask mask = ActionMask::Ones(300, 4);
  for (int r = 0; r < 300; r += 2) mask(r, r % 4) = 0;
  KnnImputer knn;
  knn.fit(actions, mask, MatrixF());
  KnnImputer reloaded;
  reloaded.load(knn.save());
  EXPECT_EQ((knn.impute(actions, mask, MatrixF()) - reloaded.impute(actions, mask, MatrixF())).cwiseAbs().maxCoeff(),
            0.0f);
}

TEST(KnnImputer, RejectsBadInput) {
  KnnImputer knn;
  ActionMask no_observed(2, 2);
  no_observed << 1, 0, 1, 0;
  EXPECT_THROW(knn.fit(MatrixF::Zero(2, 2), no_observed, MatrixF()), Error);
  EXPECT_THROW(knn.impute(MatrixF::Zero(2, 2), ActionMask::Ones(2, 2), MatrixF()), Error);  // not fitted
  EXPECT_THROW(KnnImputer(0), Error);

  knn.fit(MatrixF::Zero(3, 2), ActionMask::Ones(3, 2), MatrixF());
  KnnImputer reloaded;
  reloaded.load(knn.save());
  EXPECT_THROW(reloaded.impute(MatrixF::Zero(2, 3), ActionMask::Ones(2, 3), MatrixF()), Error);
  ModelState broken = knn.save();
  broken.arrays["fit_mask"] = MatrixF::Constant(3, 2, 2.0f);
  EXPECT_THROW(reloaded.load(broken), Error);
  broken.arrays["fit_mask"] = MatrixF::Ones(2, 2);
  EXPECT_THROW(reloaded.load(broken), Error);
}

}  // namespace
}  // namespace corimp
