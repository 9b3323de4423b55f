#include "corimp/impute/imputer_factory.h"

#include <cmath>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/impute/knn_imputer.h"
#include "corimp/impute/mean_imputer.h"
#include "corimp/impute/mice_imputer.h"
#include "corimp/impute/time_baseline_imputer.h"
#include "corimp/impute/zero_imputer.h"

namespace corimp {

namespace {

/// The settings CORIMP and corimp_ctx share, with the method's own hidden width, learning rate and batch.
template <class Config>
Config learnedImputerConfig(const ImputerSettings& settings, int hidden, float learning_rate, int batch) {
  Config config;
  config.seed = settings.seed;
  config.bounds = settings.bounds;
  if (!config.bounds.known() && std::isfinite(settings.action_low) && std::isfinite(settings.action_high))
    config.bounds = {{settings.action_low}, {settings.action_high}, "action_low/action_high"};
  config.hidden = hidden;
  config.training = EarlyStoppingConfig{};
  config.training.learning_rate = learning_rate;
  config.training.batch = batch;
  config.training.patience = settings.patience;
  config.training.max_epochs = settings.max_epochs;
  return config;
}

}  // namespace

CorimpConfig corimpConfig(const ImputerSettings& settings) {
  return learnedImputerConfig<CorimpConfig>(settings, settings.hidden, settings.lr, settings.batch);
}

ContextCorimpConfig contextCorimpConfig(const ImputerSettings& settings) {
  ContextCorimpConfig config = learnedImputerConfig<ContextCorimpConfig>(settings, settings.context_hidden,
                                                                         settings.context_lr, settings.context_batch);
  config.uncertainty = parseUncertainty(settings.uncertainty);
  config.ensemble_members = settings.ensemble_members;
  config.mean_networks = settings.mean_networks;
  config.partial_rows = settings.partial_rows;
  config.transition_deltas = settings.transition_deltas;
  return config;
}

SequenceCorimpConfig sequenceCorimpConfig(const ImputerSettings& settings) {
  SequenceCorimpConfig config = learnedImputerConfig<SequenceCorimpConfig>(settings, settings.context_hidden,
                                                                           settings.context_lr, settings.context_batch);
  config.view = parseTimeView(settings.time_view);
  config.model = parseSequenceModel(settings.sequence_model);
  return config;
}

std::vector<std::string> imputerMethods() {
  return {"zero", "mean", "hold_last", "interpolate", "mice", "knn", "corimp", "corimp_ctx", "corimp_seq"};
}

std::unique_ptr<Imputer> makeImputer(const std::string& method, const ImputerSettings& settings) {
  if (method == "zero") return std::make_unique<ZeroImputer>();
  if (method == "mean") return std::make_unique<MeanImputer>();
  if (method == "hold_last") return std::make_unique<TimeBaselineImputer>(TimeBaselineImputer::Kind::HoldLast);
  if (method == "interpolate") return std::make_unique<TimeBaselineImputer>(TimeBaselineImputer::Kind::Interpolate);
  if (method == "mice") return std::make_unique<MiceImputer>(settings.mice_rounds);
  if (method == "knn") return std::make_unique<KnnImputer>(settings.knn_neighbors);
  if (method == "corimp") return std::make_unique<CorimpImputer>(corimpConfig(settings));
  if (method == "corimp_ctx") return std::make_unique<ContextCorimpImputer>(contextCorimpConfig(settings));
  if (method == "corimp_seq") return std::make_unique<SequenceCorimpImputer>(sequenceCorimpConfig(settings));
  throw Error("unknown imputation method '" + method + "' (valid: " + joined(imputerMethods(), ", ") + ")");
}

void saveImputer(const Imputer& imputer, const std::string& path, const Metadata& extra) {
  ModelState state = imputer.save();
  for (const auto& [key, value] : extra) state.attributes.emplace(key, value);
  writeModelFile(path, state);
}

std::unique_ptr<Imputer> loadImputer(const std::string& path) { return loadImputer(readModelFile(path), path); }

std::unique_ptr<Imputer> loadImputer(const ModelState& state, const std::string& path) {
  const auto method = state.attributes.find("method");
  if (method == state.attributes.end()) throw Error(path + ": not an imputer model (no 'method' attribute)");
  std::unique_ptr<Imputer> imputer = makeImputer(method->second);
  try {
    imputer->load(state);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return imputer;
}

}  // namespace corimp
