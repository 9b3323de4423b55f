// corimp_ctx beyond the paper: a sigma for every filled entry that means what it says, training on the
// observed entries of partial rows without ever reading a missing one, and one model for any mask.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "allocation_counter.h"
#include "corimp/data/error.h"
#include "corimp/data/model_file.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/mean_imputer.h"
#include "corimp/metrics/calibration.h"
#include "corimp/metrics/rmse.h"
#include "corimp/missing/mask_generator.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

/// Four action dims sharing one latent u plus independent noise of known size 0.05, and a context that
/// tells u only roughly: the more of a row's dims are missing, the less is known of u, so the filled
/// entries' true error (and a good sigma) grows with the number of missing dims.
struct Problem {
  MatrixF truth, context;
};

Problem sharedLatent(Eigen::Index rows, unsigned seed = 5) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  Problem p{MatrixF(rows, 4), MatrixF(rows, 2)};
  for (Eigen::Index i = 0; i < rows; ++i) {
    const float u = normal(rng);
    p.context(i, 0) = u + 0.7f * normal(rng);
    p.context(i, 1) = normal(rng);  // noise the model must learn to ignore
    for (int j = 0; j < 4; ++j) p.truth(i, j) = std::tanh(0.5f * u + 0.05f * normal(rng) + 0.1f * (j - 1.5f));
  }
  return p;
}

ImputerSettings smallSettings(const std::string& uncertainty, bool partialRows) {
  ImputerSettings s;
  s.context_hidden = 64;
  s.batch = 256;
  s.patience = 8;
  s.max_epochs = 80;
  s.seed = 2;
  s.uncertainty = uncertainty;
  s.partial_rows = partialRows;
  return s;
}

ActionMask entryMask(Eigen::Index rows, double rate, std::uint64_t seed) {
  MissingSpec spec;
  spec.pattern = MissingPattern::Entry;
  spec.dim_count = 4;
  spec.rate = rate;
  spec.seed = seed;
  return generateMask(spec, rows, 4);
}

MatrixF hidden(const MatrixF& truth, const ActionMask& mask, float fill) {
  return (mask.array() == 0).select(fill, truth);
}

/// Fits corimp_ctx with `settings` on partial rows of the shared-latent problem and checks its sigma on fresh
/// rows: its mean per number of missing dims is within 15% of the error there, it grows with them (strictly
/// from dim to dim if `strictlyGrowing`), it is calibrated, and it ranks the entries by their error.
void expectSigmaThatMeansWhatItSays(const ImputerSettings& settings, bool strictlyGrowing) {
  const Problem p = sharedLatent(8000);
  const ActionMask mask = entryMask(p.truth.rows(), 0.4, 1);
  auto imputer = makeImputer("corimp_ctx", settings);
  imputer->fit(hidden(p.truth, mask, 0.0f), mask, p.context);
  ASSERT_TRUE(imputer->givesStd());

  // Fresh rows: mean sigma per number of missing dims, against the true error.
  const Problem q = sharedLatent(4000, 9);
  const ActionMask queryMask = entryMask(q.truth.rows(), 0.5, 4);
  MatrixF std;
  const MatrixF filled = imputer->imputeWithStd(hidden(q.truth, queryMask, 0.0f), queryMask, q.context, std);
  double sigma[5] = {}, squared[5] = {};
  long count[5] = {};
  for (Eigen::Index i = 0; i < q.truth.rows(); ++i) {
    const int missing = static_cast<int>((queryMask.row(i).array() == 0).count());
    for (int j = 0; j < 4; ++j) {
      if (queryMask(i, j)) {
        EXPECT_EQ(std(i, j), 0.0f) << "sigma is 0 where observed";
        continue;
      }
      sigma[missing] += std(i, j);
      squared[missing] += std::pow(filled(i, j) - q.truth(i, j), 2);
      ++count[missing];
    }
  }
  for (int m = 1; m <= 4; ++m)
    std::printf("%d missing: mean sigma %.4f, rmse %.4f (%ld entries)\n", m, sigma[m] / count[m],
                std::sqrt(squared[m] / count[m]), count[m]);
  for (int m = 1; m <= 4; ++m)
    EXPECT_NEAR(sigma[m] / count[m], std::sqrt(squared[m] / count[m]), 0.15 * std::sqrt(squared[m] / count[m]));
  // The true error grows little from 1 to 2 missing dims (0.055 -> 0.056: the noise of 0.05 dominates), so a
  // step may dip within the 15% calibration tolerance; over two steps sigma must grow.
  for (int m = 2; m <= 4 && strictlyGrowing; ++m)
    EXPECT_GT(sigma[m] / count[m], 0.95 * sigma[m - 1] / count[m - 1]) << m << " missing dims";
  if (strictlyGrowing) {
    EXPECT_GT(sigma[3] / count[3], sigma[1] / count[1]);
  }
  EXPECT_GT(sigma[4] / count[4], 2.0 * sigma[1] / count[1]);

  const CalibrationReport c = missingCalibration(filled, q.truth, queryMask, std);
  std::printf("within 1 sigma %.3f, 2 sigma %.3f; rmse most certain %.4f, least %.4f\n", c.within_1std, c.within_2std,
              c.rmse_most_certain, c.rmse_least_certain);
  EXPECT_NEAR(c.within_1std, 0.683, 0.08);
  EXPECT_NEAR(c.within_2std, 0.954, 0.04);
  EXPECT_LT(c.rmse_most_certain, 0.5 * c.rmse_least_certain);
}

TEST(ImputerUncertainty, SigmaGrowsWithTheMissingDimsAndIsCalibrated) {
  expectSigmaThatMeansWhatItSays(smallSettings("gaussian", true), true);
}

TEST(ImputerUncertainty, ThreeMeanNetworksUnderACrossFittedVarianceNetworkToo) {
  // Two more networks fit half the training rows each, and the variance network learns each row's error from
  // the one that never saw it.
  ImputerSettings settings = smallSettings("gaussian", true);
  settings.mean_networks = 3;
  expectSigmaThatMeansWhatItSays(settings, false);  // the true error falls from 1 to 2 missing dims here
}

TEST(ImputerUncertainty, AMissingEntrysStoredValueNeverReachesTheFit) {
  const Problem p = sharedLatent(1500);
  const ActionMask mask = entryMask(p.truth.rows(), 0.5, 2);
  for (const char* uncertainty : {"none", "gaussian"}) {
    const auto weights = [&](float poison) {
      ImputerSettings few = smallSettings(uncertainty, true);
      few.max_epochs = 4;
      auto imputer = makeImputer("corimp_ctx", few);
      imputer->fit(hidden(p.truth, mask, poison), mask, p.context);
      return imputer->save().arrays;
    };
    const auto clean = weights(0.0f);
    EXPECT_EQ(weights(std::numeric_limits<float>::quiet_NaN()), clean) << uncertainty << ": NaN in missing entries";
    EXPECT_EQ(weights(1e6f), clean) << uncertainty << ": 1e6 in missing entries";
  }
}

TEST(ImputerUncertainty, OneModelRepairsEntryBlockAndBurstMasksBetterThanMean) {
  const Problem p = sharedLatent(6000);
  const ActionMask trainMask = entryMask(p.truth.rows(), 0.3, 3);
  auto imputer = makeImputer("corimp_ctx", smallSettings("none", true));
  imputer->fit(hidden(p.truth, trainMask, 0.0f), trainMask, p.context);
  const Problem q = sharedLatent(3000, 11);
  MeanImputer mean;
  mean.fit(hidden(q.truth, trainMask.topRows(3000), 0.0f), trainMask.topRows(3000), MatrixF());
  for (MissingPattern pattern : {MissingPattern::Entry, MissingPattern::Block, MissingPattern::Burst}) {
    MissingSpec spec;
    spec.pattern = pattern;
    spec.dim_list = {1, 3};
    spec.rate = 0.5;
    spec.seed = 7;
    const ActionMask mask = generateMask(spec, q.truth.rows(), 4);
    const MatrixF gappy = hidden(q.truth, mask, 0.0f);
    const double model = missingRmse(imputer->impute(gappy, mask, q.context), q.truth, mask).overall;
    const double baseline = missingRmse(mean.impute(gappy, mask, MatrixF()), q.truth, mask).overall;
    std::printf("%s: corimp_ctx %.4f, mean %.4f\n", toString(pattern).c_str(), model, baseline);
    EXPECT_LT(model, 0.6 * baseline) << toString(pattern);
  }
}

TEST(ImputerUncertainty, ModelFilesWithSigmaRoundTripAndTheRowPathAgreesWithoutAllocating) {
  test::expectCounterSeesAllocations();
  const std::string dir = test::scratchDir("imputer_uncertainty");
  const Problem p = sharedLatent(1200);
  const ActionMask mask = entryMask(p.truth.rows(), 0.4, 5);
  const MatrixF gappy = hidden(p.truth, mask, 0.0f);
  // a variance network over one mean network, an ensemble's spread, a variance network over 3 mean networks
  const std::vector<std::pair<const char*, int>> kinds = {{"gaussian", 1}, {"ensemble", 1}, {"gaussian", 3}};
  for (const auto& [uncertainty, meanNetworks] : kinds) {
    ImputerSettings settings = smallSettings(uncertainty, false);
    settings.max_epochs = 3;
    settings.ensemble_members = 3;
    settings.mean_networks = meanNetworks;
    auto imputer = makeImputer("corimp_ctx", settings);
    imputer->fit(gappy, mask, p.context);
    const std::string file = dir + "/" + uncertainty + std::to_string(meanNetworks) + ".h5";
    saveImputer(*imputer, file);
    EXPECT_EQ(readModelFile(file).number("members"), std::string(uncertainty) == "ensemble" ? 3.0 : meanNetworks);
    auto loaded = loadImputer(file);
    ASSERT_TRUE(loaded->givesStd()) << uncertainty;
    MatrixF std, loadedStd;
    const MatrixF filled = imputer->imputeWithStd(gappy, mask, p.context, std);
    EXPECT_EQ(loaded->imputeWithStd(gappy, mask, p.context, loadedStd), filled) << uncertainty;
    EXPECT_EQ(loadedStd, std) << uncertainty;
    EXPECT_EQ(loaded->save().attributes, imputer->save().attributes) << uncertainty;
    EXPECT_TRUE((std.array() > 0.0f || mask.array() != 0).all()) << uncertainty << ": every filled entry has a sigma";

    RowVectorF row(4), rowStd(4);
    const auto repairRows = [&] {
      for (Eigen::Index i = 0; i < 100; ++i) {
        row = gappy.row(i);
        loaded->imputeRowWithStd(row, mask.row(i), p.context.row(i), rowStd);
      }
    };
    repairRows();  // warm-up
    for (Eigen::Index i = 0; i < 100; ++i) {
      row = gappy.row(i);
      loaded->imputeRowWithStd(row, mask.row(i), p.context.row(i), rowStd);
      for (int j = 0; j < 4; ++j) {
        EXPECT_NEAR(row[j], filled(i, j), 1e-6);
        EXPECT_NEAR(rowStd[j], std(i, j), 1e-6);
      }
    }
    EXPECT_EQ(test::allocationsDuring(repairRows), 0) << uncertainty;
  }
  // two mean networks without sigma: their mean, and a file that keeps both
  ImputerSettings twoMeans = smallSettings("none", false);
  twoMeans.max_epochs = 3;
  twoMeans.mean_networks = 2;
  auto averaged = makeImputer("corimp_ctx", twoMeans);
  averaged->fit(gappy, mask, p.context);
  saveImputer(*averaged, dir + "/two_means.h5");
  EXPECT_EQ(loadImputer(dir + "/two_means.h5")->impute(gappy, mask, p.context),
            averaged->impute(gappy, mask, p.context));
  twoMeans.mean_networks = 0;
  EXPECT_THROW(makeImputer("corimp_ctx", twoMeans)->fit(gappy, mask, p.context), Error);

  auto plain = makeImputer("corimp_ctx", smallSettings("none", false));
  EXPECT_FALSE(plain->givesStd());
  MatrixF std;
  EXPECT_THROW(plain->imputeWithStd(gappy, mask, p.context, std), Error);
  EXPECT_THROW(makeImputer("corimp_ctx", smallSettings("bayesian", false)), Error);
}

TEST(Calibration, CountsEntriesWithinSigmaAndRanksThemByCertainty) {
  MatrixF truth = MatrixF::Zero(10, 2), imputed = MatrixF::Zero(10, 2), std = MatrixF::Zero(10, 2);
  ActionMask mask = ActionMask::Ones(10, 2);
  for (int i = 0; i < 10; ++i) {
    mask(i, 1) = 0;
    imputed(i, 1) = 0.1f * (i + 1);  // errors 0.1 .. 1.0
    std(i, 1) = 0.36f;               // within 1 sigma: errors 0.1 .. 0.3; within 2: 0.1 .. 0.7
  }
  std(0, 1) = 0.01f;  // the most certain entry, error 0.1 (outside its 1 and 2 sigma)
  std(9, 1) = 9.0f;   // the least certain, error 1.0
  const CalibrationReport c = missingCalibration(imputed, truth, mask, std);
  EXPECT_EQ(c.entries, 10);
  EXPECT_DOUBLE_EQ(c.within_1std, 0.3);  // errors 0.2, 0.3 and the least certain 1.0
  EXPECT_DOUBLE_EQ(c.within_2std, 0.7);  // errors 0.2 .. 0.7 and 1.0
  EXPECT_NEAR(c.rmse_most_certain, 0.1, 1e-6);
  EXPECT_NEAR(c.rmse_least_certain, 1.0, 1e-6);
  EXPECT_THROW(missingCalibration(imputed, truth, mask, MatrixF::Zero(10, 3)), Error);
}

}  // namespace
}  // namespace corimp
