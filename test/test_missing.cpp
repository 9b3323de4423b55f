// The missing-data generator: chosen dims, rates within binomial tolerance, burst lengths,
// determinism, and the spec recorded in metadata.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "corimp/data/error.h"
#include "corimp/missing/mask_generator.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

constexpr Eigen::Index kRows = 200000;

// |observed - p| within 5 standard deviations of a binomial proportion over n trials.
void expectRate(double observed, double p, double n) {
  EXPECT_NEAR(observed, p, 5.0 * std::sqrt(p * (1 - p) / n) + 1e-12);
}

double missingFraction(const ActionMask& mask, int dim) {
  return static_cast<double>((mask.col(dim).array() == 0).count()) / mask.rows();
}

TEST(MissingSpec, ChoosesCDimsOnceFromTheSeedOrTakesTheList) {
  MissingSpec spec;
  spec.dim_count = 2;
  spec.seed = 7;
  const std::vector<int> dims = spec.chosenDims(6);
  ASSERT_EQ(dims.size(), 2u);
  EXPECT_LT(dims[0], dims[1]);
  EXPECT_EQ(dims, spec.chosenDims(6));
  bool some_other_choice = false;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    spec.seed = seed;
    some_other_choice |= spec.chosenDims(6) != dims;
  }
  EXPECT_TRUE(some_other_choice) << "the choice must depend on the seed";
  spec.dim_list = {4, 1};
  EXPECT_EQ(spec.chosenDims(6), (std::vector<int>{1, 4}));
}

TEST(MissingSpec, BadSpecsAreRefused) {
  MissingSpec spec;
  spec.dim_count = 7;
  EXPECT_THROW(spec.validate(6), Error);
  spec.dim_count = 0;
  EXPECT_THROW(spec.validate(6), Error);
  spec.dim_list = {1, 1};
  EXPECT_THROW(spec.validate(6), Error);
  spec.dim_list = {6};
  EXPECT_THROW(spec.validate(6), Error);
  spec.dim_list = {0};
  spec.rate = 1.5;
  EXPECT_THROW(spec.validate(6), Error);
  spec.rate = 0.9;
  spec.pattern = MissingPattern::Burst;
  spec.mean_burst = 2;  // 90% missing in runs of 2 leaves observed runs shorter than a row
  EXPECT_THROW(spec.validate(6), Error);
  EXPECT_THROW(parseMissingPattern("sometimes"), Error);
}

TEST(MaskGenerator, BlockDropsTheChosenDimsTogetherAtRateP) {
  MissingSpec spec;
  spec.dim_list = {1, 3};
  spec.rate = 0.3;
  spec.seed = 11;
  const ActionMask mask = generateMask(spec, kRows, 6);
  EXPECT_EQ(mask.col(1), mask.col(3)) << "block: a row loses all chosen dims at once";
  for (int dim : {0, 2, 4, 5}) EXPECT_EQ(missingFraction(mask, dim), 0.0);
  expectRate(missingFraction(mask, 1), 0.3, kRows);
  EXPECT_EQ(mask, generateMask(spec, kRows, 6)) << "same seed, same mask";
  spec.seed = 12;
  EXPECT_NE(mask, generateMask(spec, kRows, 6));
}

TEST(MaskGenerator, EntryDropsEachChosenEntryIndependently) {
  MissingSpec spec;
  spec.pattern = MissingPattern::Entry;
  spec.dim_list = {0, 2};
  spec.rate = 0.5;
  const ActionMask mask = generateMask(spec, kRows, 3);
  expectRate(missingFraction(mask, 0), 0.5, kRows);
  expectRate(missingFraction(mask, 2), 0.5, kRows);
  const double both = static_cast<double>(((mask.col(0).array() == 0) && (mask.col(2).array() == 0)).count()) / kRows;
  expectRate(both, 0.25, kRows);  // independence
}

TEST(MaskGenerator, BurstsHaveTheRequestedRateAndMeanLength) {
  MissingSpec spec;
  spec.pattern = MissingPattern::Burst;
  spec.dim_list = {1};
  spec.rate = 0.2;
  spec.mean_burst = 25;
  spec.seed = 3;
  const ActionMask mask = generateMask(spec, 1000000, 2);
  // Runs are correlated, so the rate's tolerance is wider than a binomial's: about 2% absolute here.
  EXPECT_NEAR(missingFraction(mask, 1), 0.2, 0.02);
  long runs = 0, missing = 0;
  for (Eigen::Index i = 0; i < mask.rows(); ++i) {
    missing += mask(i, 1) == 0;
    runs += mask(i, 1) == 0 && (i == 0 || mask(i - 1, 1) == 1);
  }
  EXPECT_NEAR(static_cast<double>(missing) / runs, 25.0, 2.0);
}

TEST(MaskGenerator, ApplyMissingZeroesEntriesKeepsEarlierGapsAndRecordsTheSpec) {
  Transitions data = test::syntheticDataset(2, 50, 3, 4);
  data.action_mask(0, 0) = 0;
  data.actions(0, 0) = 0.0f;
  data.metadata["imputed_by"] = "mean";
  MissingSpec spec;
  spec.dim_count = 2;
  spec.rate = 1.0;
  spec.seed = 5;
  applyMissing(data, spec);
  const std::vector<int> dims = spec.chosenDims(4);
  for (int dim : dims) {
    EXPECT_EQ((data.action_mask.col(dim).array() == 0).count(), data.rows());
    EXPECT_EQ(data.actions.col(dim).cwiseAbs().maxCoeff(), 0.0f);
  }
  EXPECT_EQ(data.action_mask(0, 0), 0) << "earlier gaps stay missing";
  EXPECT_EQ(data.metadata.count("imputed_by"), 0u);
  const auto json = nlohmann::json::parse(data.metadata.at("missing_spec"));
  EXPECT_EQ(json["pattern"], "block");
  EXPECT_EQ(json["dims"].get<std::vector<int>>(), dims);
  EXPECT_EQ(json["rate"], 1.0);
}

}  // namespace
}  // namespace corimp
