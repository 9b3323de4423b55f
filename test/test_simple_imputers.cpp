// Zero and Mean imputers, the factory, and saved imputer files.
#include <gtest/gtest.h>

#include "corimp/data/error.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/mean_imputer.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

struct Gappy {
  MatrixF actions;
  ActionMask mask;
};

Gappy gappy() {
  Gappy g;
  g.actions.resize(4, 3);
  g.actions << 1, 10, -1, 3, 0, -2, 0, 30, -3, 4, 0, -4;
  g.mask.resize(4, 3);
  g.mask << 1, 1, 1, 1, 0, 1, 0, 1, 1, 1, 0, 1;
  return g;
}

TEST(ZeroImputer, FillsZerosAndPassesObservedThrough) {
  Gappy g = gappy();
  g.actions(1, 1) = 7.0f;  // garbage under a missing entry
  auto zero = makeImputer("zero");
  zero->fit(g.actions, g.mask, MatrixF());
  const MatrixF out = zero->impute(g.actions, g.mask, MatrixF());
  EXPECT_EQ(out(1, 1), 0.0f);
  EXPECT_EQ(out(0, 0), 1.0f);
  EXPECT_EQ(out(3, 2), -4.0f);
}

TEST(MeanImputer, UsesTheMeanOfObservedEntriesOnly) {
  const Gappy g = gappy();
  MeanImputer mean;
  mean.fit(g.actions, g.mask, MatrixF());
  EXPECT_FLOAT_EQ(mean.means()[0], (1 + 3 + 4) / 3.0f);
  EXPECT_FLOAT_EQ(mean.means()[1], (10 + 30) / 2.0f);
  const MatrixF out = mean.impute(g.actions, g.mask, MatrixF());
  EXPECT_FLOAT_EQ(out(2, 0), 8.0f / 3.0f);
  EXPECT_FLOAT_EQ(out(1, 1), 20.0f);
  EXPECT_FLOAT_EQ(out(3, 1), 20.0f);
  for (Eigen::Index i = 0; i < 4; ++i)
    for (Eigen::Index j = 0; j < 3; ++j)
      if (g.mask(i, j)) {
        EXPECT_EQ(out(i, j), g.actions(i, j)) << "observed entries are untouched";
      }
}

TEST(MeanImputer, RefusesAColumnWithNothingObservedAndAMismatchedMask) {
  Gappy g = gappy();
  g.mask.col(1).setZero();
  MeanImputer mean;
  EXPECT_THROW(mean.fit(g.actions, g.mask, MatrixF()), Error);
  EXPECT_THROW(mean.fit(g.actions, ActionMask::Ones(3, 3), MatrixF()), Error);
}

TEST(ImputerFactory, SavedImputersReloadToIdenticalAnswers) {
  const std::string dir = test::scratchDir("saved_imputers");
  const Gappy g = gappy();
  for (const std::string& method : imputerMethods()) {
    ImputerSettings options;
    options.hidden = 8;
    options.max_epochs = 2;
    Transitions data = test::syntheticDataset(1, 400, 2, 3);
    for (Eigen::Index i = 0; i < data.rows(); i += 3) data.action_mask(i, 1) = 0;
    auto imputer = makeImputer(method, options);
    imputer->fit(data.actions, data.action_mask, data.observations);
    saveImputer(*imputer, dir + "/" + method + ".h5", {{"trained_on", "test"}});
    auto loaded = loadImputer(dir + "/" + method + ".h5");
    EXPECT_EQ(loaded->name(), method);
    EXPECT_EQ(loaded->impute(data.actions, data.action_mask, data.observations),
              imputer->impute(data.actions, data.action_mask, data.observations))
        << method;
  }
}

TEST(ImputerFactory, UnknownMethodsAndForeignFilesAreErrors) {
  try {
    makeImputer("magic");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("valid: zero, mean"), std::string::npos) << e.what();
  }
  const std::string dir = test::scratchDir("foreign_model");
  writeModelFile(dir + "/x.h5", ModelState{{{"w", MatrixF::Ones(2, 2)}}, {}});
  EXPECT_THROW(loadImputer(dir + "/x.h5"), Error);
  EXPECT_THROW(loadImputer(dir + "/absent.h5"), Error);
}

}  // namespace
}  // namespace corimp
