// What fitting an imputer outside the imputer means (impute_dataset and train_imputer_node share it):
// the context kinds, the repaired copy with its mask and provenance, and the epoch hook of the
// learned imputers, which sees every epoch in order and can end training early. The settings list the
// tool's flags and the node's params come from names every setting once, and config/train.yaml
// documents each param.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>

#include "corimp/data/error.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/corimp_imputer.h"
#include "corimp/impute/imputer_training.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

TEST(ImputationContext, TransitionStateOrNothing) {
  const Transitions data = test::gappyHopperDataset(50);
  EXPECT_EQ(imputationContext(data, "transition").cols(), 22);
  EXPECT_TRUE(imputationContext(data, "transition").rightCols(11).isApprox(data.next_observations));
  EXPECT_TRUE(imputationContext(data, "state").isApprox(data.observations));
  EXPECT_EQ(imputationContext(data, "none").cols(), 0);
  EXPECT_EQ(imputationContext(data, "none").rows(), 50);
  EXPECT_THROW(imputationContext(data, "future"), Error);
}

TEST(RepairedDataset, FillsTheMissingEntriesAndKeepsTheMask) {
  const Transitions data = test::gappyHopperDataset(300);
  ImputerSettings options;
  options.hidden = 16;
  options.max_epochs = 5;
  auto imputer = makeImputer("mean", options);
  const MatrixF context = imputationContext(data, "none");
  imputer->fit(data.actions, data.action_mask, context);
  const Transitions repaired = repairedDataset(data, *imputer, context, "gappy.hdf5");
  EXPECT_TRUE(repaired.action_mask == data.action_mask);
  EXPECT_EQ(repaired.metadata.at("imputed_by"), "mean");
  EXPECT_EQ(repaired.metadata.at("imputed_from"), "gappy.hdf5");
  EXPECT_NE(repaired.actions(0, 2), 0.0f) << "row 0 misses a2: it holds the column mean now";
  EXPECT_EQ(repaired.actions(1, 2), data.actions(1, 2)) << "observed entries pass through";
  const Metadata withLayout = {{"state_layout", "{...}"}};
  EXPECT_EQ(imputerProvenance("gappy.hdf5", "none", withLayout),
            (Metadata{{"trained_on", "gappy.hdf5"}, {"context", "none"}}));  // a model that sees no state
  EXPECT_EQ(imputerProvenance("gappy.hdf5", "state", withLayout),
            (Metadata{{"trained_on", "gappy.hdf5"}, {"context", "state"}, {"state_layout", "{...}"}}));
}

// Both learned imputers report epochs 1, 2, ... and stop when the hook says so.
TEST(EpochHook, SeesEveryEpochAndCanStopTraining) {
  const Transitions data = test::gappyHopperDataset(600);
  for (const std::string method : {"corimp", "corimp_ctx"}) {
    std::vector<EpochProgress> epochs;
    ImputerSettings options;
    options.hidden = 16;
    options.context_hidden = 16;
    options.batch = 128;
    options.context_batch = 128;
    options.max_epochs = 100;
    options.patience = 100;
    FitProgress progress;
    progress.report = [&](const EpochProgress& epoch) { epochs.push_back(epoch); };
    progress.stop = [&] { return epochs.back().epoch >= 4; };
    auto imputer = makeImputer(method, options);
    imputer->fit(data.actions, data.action_mask, imputationContext(data, "state"), progress);
    ASSERT_EQ(epochs.size(), 4u) << method;
    for (std::size_t i = 0; i < epochs.size(); ++i) {
      EXPECT_EQ(epochs[i].epoch, static_cast<int>(i) + 1) << method;
      EXPECT_EQ(epochs[i].max_epochs, 100) << method;
      EXPECT_TRUE(std::isfinite(epochs[i].train_loss) && epochs[i].train_loss > 0.0) << method;
      EXPECT_LE(epochs[i].best_validation_loss, epochs[i].validation_loss) << method;
    }
    const MatrixF filled = imputer->impute(data.actions, data.action_mask, imputationContext(data, "state"));
    EXPECT_TRUE(filled.allFinite()) << method << ": the weights kept so far impute";
  }
  ImputerSettings options;
  options.hidden = 16;
  options.max_epochs = 100;
  int epochsSeen = 0;
  FitProgress stopAfterTwo;
  stopAfterTwo.report = [&](const EpochProgress& epoch) { epochsSeen = epoch.epoch; };
  stopAfterTwo.stop = [&] { return epochsSeen >= 2; };
  CorimpImputer corimp(corimpConfig(options));
  corimp.fit(data.actions, data.action_mask, MatrixF(data.rows(), 0), stopAfterTwo);
  EXPECT_EQ(corimp.trainingReport().epochs, 2);
  EXPECT_FALSE(corimp.trainingReport().stopped_early) << "a hook's stop is not patience running out";
}

TEST(ImputerOptions, EverySettingOnceAndDocumentedInTrainYaml) {
  // The params config/train.yaml lists under imputer_training, set or commented out.
  std::ifstream yaml(std::string(CORIMP_TEST_DIR) + "/../config/train.yaml");
  ASSERT_TRUE(yaml) << "config/train.yaml";
  std::set<std::string> documented;
  bool inImputerSection = false;
  for (std::string line; std::getline(yaml, line);) {
    if (!line.empty() && line[0] != ' ' && line[0] != '#') inImputerSection = line == "imputer_training:";
    const std::size_t key = line.find_first_not_of(" #"), colon = line.find(':');
    if (inImputerSection && line.rfind("  ", 0) == 0 && key != std::string::npos && colon != std::string::npos &&
        line.find(' ', key) > colon)
      documented.insert(line.substr(key, colon - key));
  }
  ImputerSettings options;
  std::set<std::string> params;
  std::set<const void*> fields;
  forEachImputerOption(options, [&](const ImputerOption& option, auto& field) {
    EXPECT_TRUE(params.insert(option.param).second) << "param " << option.param << " twice";
    EXPECT_TRUE(fields.insert(&field).second) << option.param << " sets a field another setting sets";
    EXPECT_EQ(documented.count(option.param), 1u) << option.param << " is not in config/train.yaml";
    if (option.flag != nullptr) {
      std::string flag = "--" + std::string(option.param);
      std::replace(flag.begin(), flag.end(), '_', '-');
      EXPECT_EQ(option.flag, flag) << "the flag is the param with '-' for '_'";
    }
  });
}

/// what checkImputerSettings refuses `settings` with after `change` ("" if it accepts them)
std::string imputerSettingsRefusal(const std::function<void(ImputerSettings&)>& change) {
  ImputerSettings settings = toolImputerSettings();
  change(settings);
  try {
    checkImputerSettings(settings);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Every rule of the table, broken once: the tool, the node and an experiment refuse these alike (their tests say
// so with their own words around it), before any work, whichever method would read the setting.
TEST(ImputerOptions, EachRuleRefusesWithTheSettingNamed) {
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings&) {}), "");  // the defaults keep every rule
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.action_low = NAN; }), "");  // NaN: the data's own
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.knn_neighbors = 0; }),
            "knn_neighbors (--knn-neighbors) must be positive, got 0");
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.max_epochs = -3; }),
            "max_epochs (--max-epochs) must be positive, got -3");
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.lr = -1e-4f; }),
            "lr (--lr) must be a finite number, not negative, got -9.99999975e-05");
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.context_lr = INFINITY; }),
            "context_lr (--context-lr) must be a finite number, not negative, got inf");
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.uncertainty = "bayes"; }),
            "uncertainty (--uncertainty) is 'bayes', expected one of none, gaussian, ensemble");
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.time_view = "future"; }),
            "time_view (--time-view) is 'future', expected one of both, past, next_step");
  EXPECT_EQ(imputerSettingsRefusal([](ImputerSettings& s) { s.lr = 0.0f; }), "");  // frozen, but a run
}

TEST(SettingRule, ARuleThatDoesNotFitItsFieldIsTheTablesMistake) {
  EXPECT_THROW(keepsSettingRule(SettingRule::Count, 0.5, {}, "x"), Error);
  EXPECT_THROW(keepsSettingRule(SettingRule::Fraction, 3, {}, "x"), Error);
  EXPECT_THROW(keepsSettingRule(SettingRule::OneOf, true, {}, "x"), Error);
  EXPECT_TRUE(keepsSettingRule(SettingRule::CountOrZero, 0, {}, "x"));
  EXPECT_FALSE(keepsSettingRule(SettingRule::Count, std::uint64_t{0}, {}, "x"));
  EXPECT_TRUE(keepsSettingRule(SettingRule::AnyInteger, -7, {}, "x"));
  EXPECT_FALSE(keepsSettingRule(SettingRule::Fraction, 1.5, {}, "x"));
  EXPECT_FALSE(keepsSettingRule(SettingRule::Widths, std::vector<int>{256, 0}, {}, "x"));
  EXPECT_FALSE(keepsSettingRule(SettingRule::Widths, std::vector<int>{}, {}, "x"));
  EXPECT_TRUE(keepsSettingRule(SettingRule::OneOf, std::string("b"), {"a", "b"}, "x"));
}

}  // namespace
}  // namespace corimp
