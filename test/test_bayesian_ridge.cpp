// BayesianRidge against numbers printed by scikit-learn 1.2.1 (BayesianRidge() defaults, float64).
#include <gtest/gtest.h>

#include "corimp/data/error.h"
#include "corimp/impute/bayesian_ridge.h"

namespace corimp {
namespace {

TEST(BayesianRidge, MatchesScikitLearnOnSmallProblem) {
  Eigen::MatrixXd x(6, 2);
  x << 1, 2, 3, 1, 4, 5, 6, 2, 7, 7, 2, 9;
  VectorD y(6);
  y << 1, 2, 4, 3, 8, 5;
  BayesianRidge regression;
  regression.fit(LinearMoments::fromSamples(x, y));
  EXPECT_NEAR(regression.coef()[0], 0.584059283869, 1e-10);
  EXPECT_NEAR(regression.coef()[1], 0.546640304719, 1e-10);
  EXPECT_NEAR(regression.intercept(), -0.7743352419461815, 1e-10);
  EXPECT_NEAR(regression.alpha(), 2.217712717739727, 1e-9);
  EXPECT_NEAR(regression.lambda(), 3.008421508788482, 1e-9);
  EXPECT_EQ(regression.iterations(), 4);
}

// sklearn's docstring example: collinear inputs, so one direction of X^T X is a null space.
TEST(BayesianRidge, HandlesRankDeficientDesign) {
  Eigen::MatrixXd x(3, 2);
  x << 0, 0, 1, 1, 2, 2;
  VectorD y(3);
  y << 0, 1, 2;
  BayesianRidge regression;
  regression.fit(LinearMoments::fromSamples(x, y));
  const VectorD point = VectorD::Ones(2);
  EXPECT_NEAR(regression.predict(point.data()), 1.0, 1e-9);
  EXPECT_NEAR(regression.coef()[0], 0.499999749918, 1e-9);
  EXPECT_NEAR(regression.coef()[1], 0.499999750083, 1e-9);
}

TEST(BayesianRidge, RejectsEmptyTrainingSet) {
  BayesianRidge regression;
  EXPECT_THROW(regression.fit(LinearMoments::fromSamples(Eigen::MatrixXd(0, 2), VectorD(0))), Error);
}

}  // namespace
}  // namespace corimp
