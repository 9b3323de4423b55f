// Metrics: RMSE over missing entries; distance correlation against the O(n^2) definition and
// against the dcor package's documented values.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "corimp/data/error.h"
#include "corimp/metrics/distance_correlation.h"
#include "corimp/metrics/rmse.h"

namespace corimp {
namespace {

// The textbook V-statistic: double-centred distance matrices, O(n^2).
double bruteForceDcor(const VectorD& x, const VectorD& y) {
  const Eigen::Index n = x.size();
  const auto centred = [n](const VectorD& v) {
    MatrixD d(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) d(i, j) = std::abs(v[i] - v[j]);
    const VectorD row = d.rowwise().mean();
    const double all = d.mean();
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) d(i, j) += all - row[i] - row[j];
    return d;
  };
  const MatrixD a = centred(x), b = centred(y);
  const double xy = (a.array() * b.array()).mean(), xx = (a.array() * a.array()).mean(),
               yy = (b.array() * b.array()).mean();
  return xx > 0 && yy > 0 ? std::sqrt(std::max(0.0, xy / std::sqrt(xx * yy))) : 0.0;
}

TEST(DistanceCorrelation, EqualsTheQuadraticDefinition) {
  std::mt19937 rng(4);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 5; ++trial) {
    const int n = 300 + 50 * trial;
    VectorD x(n), y(n);
    for (int i = 0; i < n; ++i) {
      x[i] = normal(rng);
      y[i] = trial * 0.3 * x[i] * x[i] + normal(rng);
      if (trial == 4) x[i] = std::round(x[i] * 2) / 2;  // heavy ties
    }
    EXPECT_NEAR(distanceCorrelation(x, y), bruteForceDcor(x, y), 1e-9) << "trial " << trial;
  }
}

TEST(DistanceCorrelation, DetectsDependenceAndIndependence) {
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  const int n = 20000;
  VectorD x(n), y(n), z(n);
  for (int i = 0; i < n; ++i) {
    x[i] = normal(rng);
    y[i] = x[i] * x[i];  // dependent, yet uncorrelated in Pearson's sense
    z[i] = normal(rng);
  }
  EXPECT_GT(distanceCorrelation(x, y), 0.4);
  EXPECT_LT(distanceCorrelation(x, z), 0.05);
  EXPECT_NEAR(distanceCorrelation(x, (3.0 * x.array() + 1.0).matrix()), 1.0, 1e-9);
}

TEST(DistanceCorrelation, MatchesTheDcorPackageExample) {
  // dcor docs: a = rows [1,2,3,4] .. [13,14,15,16], b = [1,0,0,1]; for the first column of a
  // (univariate, same distances up to a factor 2 for the 4-d rows) dCor(a, b) = 0.5266403.
  VectorD a(4), b(4);
  a << 1, 5, 9, 13;
  b << 1, 0, 0, 1;
  EXPECT_NEAR(distanceCorrelation(a, b), 0.5266403, 1e-7);
}

TEST(DistanceCorrelation, MatrixIsSymmetricWithUnitDiagonal) {
  MatrixF data = MatrixF::Random(500, 4);
  data.col(3) = data.col(0).array().square();
  const MatrixD m = distanceCorrelationMatrix(data);
  EXPECT_TRUE(m.isApprox(m.transpose()));
  for (int j = 0; j < 4; ++j) EXPECT_DOUBLE_EQ(m(j, j), 1.0);
  EXPECT_NEAR(m(0, 3), bruteForceDcor(data.col(0).cast<double>(), data.col(3).cast<double>()), 1e-9);
  data(2, 2) = std::nanf("");
  EXPECT_THROW(distanceCorrelationMatrix(data), Error);
}

TEST(Rmse, CountsOnlyMissingEntries) {
  MatrixF truth(3, 2), imputed(3, 2);
  truth << 1, 2, 3, 4, 5, 6;
  imputed << 9, 2, 3, 5, 5, 8;  // (0,0) is wrong but observed: must not count
  ActionMask mask(3, 2);
  mask << 1, 1, 1, 0, 1, 0;
  const RmseReport r = missingRmse(imputed, truth, mask);
  EXPECT_NEAR(r.overall, std::sqrt((1.0 + 4.0) / 2.0), 1e-12);
  EXPECT_TRUE(std::isnan(r.per_dim[0]));
  EXPECT_NEAR(r.per_dim[1], std::sqrt(2.5), 1e-12);
  EXPECT_EQ(r.missing, (std::vector<long>{0, 2}));
  EXPECT_THROW(missingRmse(imputed, MatrixF::Zero(2, 2), mask), Error);
}

}  // namespace
}  // namespace corimp
