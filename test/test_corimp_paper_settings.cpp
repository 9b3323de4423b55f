// CORIMP's defaults are the paper's (every other test overrides them for speed, so this one pins them),
// and a fit whose validation loss is never finite fails instead of returning an untrained network.
// check_corimp_torch.py compares the training loop itself with PyTorch.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "corimp/data/error.h"
#include "corimp/impute/complete_row_split.h"
#include "corimp/impute/corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"

namespace corimp {
namespace {

// rows x 4 actions in [-1, 1], dims 2 and 3 missing together in every other row (the block protocol)
void blockData(Eigen::Index rows, MatrixF& actions, ActionMask& mask) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  actions.resize(rows, 4);
  mask = ActionMask::Ones(rows, 4);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < 4; ++j) actions(i, j) = uniform(rng);
    if (i % 2 == 1) {
      mask.row(i).tail(2).setZero();
      actions.row(i).tail(2).setZero();
    }
  }
}

TEST(CorimpPaperSettings, DefaultsAreThePapers) {
  // Paper section 4: 2 x 1024 ReLU + Dropout 0.1, Adam 1e-4, batch 1024, Huber delta 1, patience 35.
  const CorimpConfig defaults;
  EXPECT_EQ(defaults.hidden, 1024);
  EXPECT_FLOAT_EQ(defaults.dropout, 0.1f);
  EXPECT_FLOAT_EQ(defaults.training.learning_rate, 1e-4f);
  EXPECT_EQ(defaults.training.batch, 1024);
  EXPECT_FLOAT_EQ(defaults.training.huber_delta, 1.0f);
  EXPECT_EQ(defaults.training.patience, 35);
  EXPECT_EQ(defaults.training.max_epochs, 1000) << "ours, not the paper's (README, impute_dataset --help)";
  EXPECT_FALSE(defaults.bounds.known()) << "the clamp bounds come from the data (datasetActionBounds), never a default";

  // 70/15/15 of the complete rows.
  ActionMask mask = ActionMask::Ones(200, 4);
  mask.bottomRows(100).col(3).setZero();
  std::mt19937_64 rng(0);
  const CompleteRowSplit split = splitCompleteRows("corimp", mask, rng);
  EXPECT_EQ(split.train.size(), 70u);
  EXPECT_EQ(split.validation.size(), 15u);
  EXPECT_EQ(split.test.size(), 15u);
  for (const auto* part : {&split.train, &split.validation, &split.test})
    for (Eigen::Index row : *part) EXPECT_LT(row, 100) << "an incomplete row was used for training";

  // The network a default fit builds (one epoch, to keep the test short: only the cap is changed).
  MatrixF actions;
  blockData(40, actions, mask);
  ImputerSettings options;
  options.max_epochs = 1;
  options.bounds = {{-1.0f}, {1.0f}, "a D4RL env's action space"};
  const auto imputer = makeImputer("corimp", options);
  imputer->fit(actions, mask, MatrixF(40, 0));
  const ModelState saved = imputer->save();
  EXPECT_EQ(saved.attribute("architecture"),
            "Linear(2, 1024)+ReLU+Dropout(0.1) -> Linear(1024, 1024)+ReLU+Dropout(0.1) -> Linear(1024, 2)");
  EXPECT_EQ(saved.attribute("action_low"), "-1") << "the paper's clamp, applied in action units";
  EXPECT_EQ(saved.attribute("action_high"), "1");
  EXPECT_EQ(saved.number("hidden"), 1024);
  EXPECT_FLOAT_EQ(static_cast<float>(saved.number("learning_rate")), 1e-4f);
  EXPECT_EQ(saved.number("batch"), 1024);
  EXPECT_EQ(saved.number("patience"), 35);
}

TEST(CorimpPaperSettings, NeverFiniteValidationLossIsAnError) {
  // An infinite target: every validation loss is inf, so no epoch is ever "best" (the training
  // gradient stays finite, since Huber's is clipped at delta).
  MatrixF actions;
  ActionMask mask;
  blockData(60, actions, mask);
  for (Eigen::Index i = 0; i < actions.rows(); ++i)
    if (mask(i, 3) != 0) actions(i, 3) = std::numeric_limits<float>::infinity();
  ImputerSettings options;
  options.hidden = 8;
  options.patience = 3;
  options.max_epochs = 20;
  for (const char* method : {"corimp", "corimp_ctx"}) {
    SCOPED_TRACE(method);
    const auto imputer = makeImputer(method, options);
    try {
      imputer->fit(actions, mask, MatrixF(60, 0));
      ADD_FAILURE() << "fit returned a network that never had a finite validation loss";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("validation loss was never finite in 3 epochs"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace corimp
