// CORIMP learns nonlinear inter-dimension structure (beats column means clearly), stops early,
// reloads to identical predictions, and rejects data it cannot handle with clear errors.
// A small hidden width keeps the whole file to a few seconds; the architecture is otherwise the paper's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "corimp/data/error.h"
#include "corimp/impute/corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"

namespace corimp {
namespace {

struct Dataset {
  MatrixF truth;
  MatrixF actions;  // missing entries written as 0.0, the paper's convention
  ActionMask mask;
};

// dims 0, 1 free in [-1, 1]; dims 2, 3 nonlinear functions of them plus small noise. Block protocol
// on dims {2, 3} with rate 0.5, and dim 3 alone dropped in another 10% of rows.
Dataset correlatedActions(Eigen::Index rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  std::uniform_real_distribution<float> draw(0.0f, 1.0f);
  Dataset data{MatrixF(rows, 4), MatrixF(rows, 4), ActionMask::Ones(rows, 4)};
  for (Eigen::Index i = 0; i < rows; ++i) {
    const float a0 = uniform(rng), a1 = uniform(rng);
    data.truth.row(i) << a0, a1, 0.9f * std::sin(2.5f * a0) * std::cos(1.5f * a1) + noise(rng),
        std::tanh(2.0f * a0 * a1) + noise(rng);
    const float u = draw(rng);
    if (u < 0.5f)
      data.mask.row(i).tail(2).setZero();
    else if (u < 0.6f)
      data.mask(i, 3) = 0;
  }
  data.actions = (data.mask.array() != 0).select(data.truth, 0.0f);
  return data;
}

ImputerSettings smallOptions() {
  ImputerSettings options;
  options.seed = 3;
  options.hidden = 64;
  options.batch = 128;
  options.lr = 3e-3f;
  options.patience = 8;
  options.max_epochs = 400;
  options.bounds = {{-1.0f}, {1.0f}, "the fixture's action range"};
  return options;
}

double rmseOverMissing(const MatrixF& imputed, const Dataset& data) {
  double sum = 0.0;
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < imputed.rows(); ++i) {
    for (Eigen::Index j = 0; j < imputed.cols(); ++j) {
      if (data.mask(i, j) != 0) continue;
      sum += std::pow(static_cast<double>(imputed(i, j)) - data.truth(i, j), 2);
      ++count;
    }
  }
  return std::sqrt(sum / count);
}

template <class Action>
void expectErrorMentioning(Action action, const std::string& fragment) {
  try {
    action();
    ADD_FAILURE() << "no Error thrown, expected one mentioning '" << fragment << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// One fit shared by the tests that only inspect it.
class CorimpFitted : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new Dataset(correlatedActions(8000, 1));
    imputer_ = new CorimpImputer(corimpConfig(smallOptions()));
    imputer_->fit(data_->actions, data_->mask, MatrixF());
  }
  static void TearDownTestSuite() {
    delete imputer_;
    delete data_;
  }
  static Dataset* data_;
  static CorimpImputer* imputer_;
};
Dataset* CorimpFitted::data_ = nullptr;
CorimpImputer* CorimpFitted::imputer_ = nullptr;

TEST_F(CorimpFitted, SplitsDimsAndRowsAsThePaper) {
  EXPECT_EQ(imputer_->inputDims(), (std::vector<Eigen::Index>{0, 1}));
  EXPECT_EQ(imputer_->outputDims(), (std::vector<Eigen::Index>{2, 3}));
  const CorimpTrainingReport& report = imputer_->trainingReport();
  const Eigen::Index complete = (data_->mask.array() != 0).rowwise().all().count();
  EXPECT_EQ(report.train_rows + report.validation_rows + report.test_rows, complete);
  EXPECT_NEAR(static_cast<double>(report.train_rows) / complete, 0.70, 0.001);
  EXPECT_NEAR(static_cast<double>(report.validation_rows) / complete, 0.15, 0.001);
}

TEST_F(CorimpFitted, BeatsMeanImputationClearly) {
  const MatrixF imputed = imputer_->impute(data_->actions, data_->mask, MatrixF());
  // Mean baseline: column means of the observed entries.
  const RowVectorF means = ((data_->mask.array() != 0).select(data_->actions, 0.0f).colwise().sum().array() /
                            data_->mask.cast<float>().colwise().sum().array())
                               .matrix();
  MatrixF meanImputed = data_->actions;
  for (Eigen::Index i = 0; i < meanImputed.rows(); ++i) {
    for (Eigen::Index j = 0; j < 4; ++j) {
      if (data_->mask(i, j) == 0) meanImputed(i, j) = means(j);
    }
  }
  const double corimpRmse = rmseOverMissing(imputed, *data_), meanRmse = rmseOverMissing(meanImputed, *data_);
  const CorimpTrainingReport& report = imputer_->trainingReport();
  std::printf("RMSE over missing entries: corimp %.4f, mean %.4f; corimp test split %.4f; %d epochs, %.0f rows/s\n",
              corimpRmse, meanRmse, report.test_rmse, report.epochs, report.rows_per_second);
  EXPECT_LT(corimpRmse, 0.25 * meanRmse);
  EXPECT_LT(report.test_rmse, 0.25 * meanRmse);
  // observed entries pass through bit-exact; only mask == 0 entries change
  EXPECT_TRUE(((data_->mask.array() == 0) || (imputed.array() == data_->actions.array())).all());
  EXPECT_TRUE((imputed.array().abs() <= 1.0f).all());
}

TEST_F(CorimpFitted, EarlyStoppingStopsAndKeepsTheBestEpoch) {
  const CorimpTrainingReport& report = imputer_->trainingReport();
  EXPECT_TRUE(report.stopped_early);
  EXPECT_LT(report.epochs, smallOptions().max_epochs);
  EXPECT_EQ(report.epochs, report.best_epoch + smallOptions().patience);
  EXPECT_GT(report.best_validation_loss, 0.0);
}

TEST_F(CorimpFitted, SavedModelReloadsToIdenticalPredictions) {
  const std::string path = ::testing::TempDir() + "corimp_model.h5";
  saveImputer(*imputer_, path, {{"source", "test"}});
  const std::unique_ptr<Imputer> loaded = loadImputer(path);
  ASSERT_EQ(loaded->name(), "corimp");
  EXPECT_EQ(loaded->impute(data_->actions, data_->mask, MatrixF()),
            imputer_->impute(data_->actions, data_->mask, MatrixF()));
  const auto& reloaded = dynamic_cast<const CorimpImputer&>(*loaded);
  EXPECT_EQ(reloaded.trainingReport().epochs, imputer_->trainingReport().epochs);
  EXPECT_EQ(reloaded.trainingReport().test_rmse, imputer_->trainingReport().test_rmse);
  const ModelState state = imputer_->save();
  EXPECT_EQ(reloaded.save().attributes, state.attributes) << "load restores every attribute save writes";
  EXPECT_EQ(state.attribute("input_dims"), "0,1");
  EXPECT_EQ(state.attribute("output_dims"), "2,3");
  EXPECT_EQ(state.array("layer0/weight").rows(), 64);
  EXPECT_EQ(state.array("layer2/weight").rows(), 2);
  std::remove(path.c_str());
}

TEST_F(CorimpFitted, RejectsDataTheModelCannotServe) {
  // a model fitted on 4 dims, data with 5
  expectErrorMentioning([&] { imputer_->impute(MatrixF::Zero(3, 5), ActionMask::Ones(3, 5), MatrixF()); },
                        "fitted on 4");
  // dim 0 never went missing in the fit data, so it is an input
  ActionMask mask = ActionMask::Ones(2, 4);
  mask(1, 0) = 0;
  expectErrorMentioning([&] { imputer_->impute(MatrixF::Zero(2, 4), mask, MatrixF()); }, "row 1 misses action dim 0");
}

TEST(Corimp, RejectsUnusableFitData) {
  CorimpImputer imputer(corimpConfig(smallOptions()));
  expectErrorMentioning([&] { imputer.impute(MatrixF::Zero(1, 2), ActionMask::Ones(1, 2), MatrixF()); }, "not fitted");
  // dim 0 always observed, every row misses dim 1 or dim 2: no complete row
  ActionMask noComplete = ActionMask::Ones(20, 3);
  for (Eigen::Index i = 0; i < 20; ++i) noComplete(i, 1 + i % 2) = 0;
  expectErrorMentioning([&] { imputer.fit(MatrixF::Zero(20, 3), noComplete, MatrixF()); }, "no complete row");
  // every dim missing somewhere: C_available empty
  ActionMask allDims = ActionMask::Ones(20, 3);
  for (Eigen::Index j = 0; j < 3; ++j) allDims(j, j) = 0;
  expectErrorMentioning([&] { imputer.fit(MatrixF::Zero(20, 3), allDims, MatrixF()); }, "C_available");
  expectErrorMentioning([&] { imputer.fit(MatrixF::Zero(20, 3), ActionMask::Ones(20, 3), MatrixF()); },
                        "no action dim has a missing entry");
  ActionMask fewComplete = ActionMask::Ones(6, 2);
  fewComplete(0, 1) = 0;
  expectErrorMentioning([&] { imputer.fit(MatrixF::Zero(6, 2), fewComplete, MatrixF()); }, "too few");
  expectErrorMentioning([&] { imputer.fit(MatrixF::Zero(6, 2), ActionMask::Ones(5, 2), MatrixF()); }, "mask");
}

TEST(Corimp, SameSeedSameModel) {
  const Dataset data = correlatedActions(600, 2);
  ImputerSettings options = smallOptions();
  options.max_epochs = 3;
  CorimpImputer first(corimpConfig(options)), second(corimpConfig(options));
  first.fit(data.actions, data.mask, MatrixF());
  second.fit(data.actions, data.mask, MatrixF());
  EXPECT_EQ(first.impute(data.actions, data.mask, MatrixF()), second.impute(data.actions, data.mask, MatrixF()));
  EXPECT_FALSE(first.trainingReport().stopped_early);
  EXPECT_EQ(first.trainingReport().epochs, 3);
}

}  // namespace
}  // namespace corimp
