#include "corimp/impute/corimp_imputer.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <tuple>

#include "corimp/data/error.h"
#include "corimp/impute/complete_row_split.h"
#include "corimp/impute/mask_checks.h"
#include "corimp/nn/loss.h"
#include "mean_and_std.h"
#include "saved_settings.h"

namespace corimp {
namespace {

using Index = Eigen::Index;

std::string joinDims(const std::vector<Index>& dims) {
  std::string text;
  for (Index d : dims) text += (text.empty() ? "" : ",") + std::to_string(d);
  return text;
}

std::vector<Index> dimsAttribute(const ModelState& state, const std::string& name, Index actionDim) {
  std::vector<Index> dims;
  std::stringstream text(state.attribute(name));
  for (std::string item; std::getline(text, item, ',');) {
    try {
      dims.push_back(std::stol(item));
    } catch (const std::exception&) {
      throw Error("corimp: model attribute '" + name + "' is '" + state.attribute(name) +
                  "', expected comma-separated dim indices");
    }
    if (dims.back() < 0 || dims.back() >= actionDim) {
      throw Error("corimp: model attribute '" + name + "' names dim " + std::to_string(dims.back()) + " outside 0.." +
                  std::to_string(actionDim - 1));
    }
  }
  if (dims.empty()) throw Error("corimp: model attribute '" + name + "' lists no dims");
  return dims;
}

// rows x dims of `actions`, standardised with `mean` and `std` (one per dim)
MatrixF gather(const MatrixF& actions, const std::vector<Index>& rows, const std::vector<Index>& dims,
               const RowVectorF& mean, const RowVectorF& std) {
  MatrixF out(static_cast<Index>(rows.size()), static_cast<Index>(dims.size()));
  for (Index r = 0; r < out.rows(); ++r) {
    for (Index c = 0; c < out.cols(); ++c) out(r, c) = (actions(rows[r], dims[c]) - mean[c]) / std[c];
  }
  return out;
}

// Mean and standard deviation of `actions`' columns `dims` over `rows` (meanAndStd's).
void columnStats(const MatrixF& actions, const std::vector<Index>& rows, const std::vector<Index>& dims,
                 RowVectorF& mean, RowVectorF& std) {
  const Index n = static_cast<Index>(dims.size());
  mean.resize(n);
  std.resize(n);
  for (Index c = 0; c < n; ++c)
    std::tie(mean[c], std[c]) = meanAndStd([&](auto&& add) {
      for (Index i : rows) add(actions(i, dims[c]));
    });
}

// Whether row `row` has an observed entry: a row with none does not make its dims "sometimes missing".
bool anyObserved(const ActionMask& mask, Index row) { return (mask.row(row).array() != 0).any(); }

}  // namespace

CorimpImputer::CorimpImputer(const CorimpConfig& config) : config_(config) {}

nn::Mlp CorimpImputer::buildNetwork(std::uint64_t seed) const {
  nn::Mlp net(static_cast<Index>(inputDims_.size()), seed);
  net.linear(config_.hidden).relu().dropout(config_.dropout);
  net.linear(config_.hidden).relu().dropout(config_.dropout);
  net.linear(static_cast<Index>(outputDims_.size()));  // standardised; toAction clamps in action units
  return net;
}

const nn::Mlp& CorimpImputer::fittedNetwork() const {
  if (!network_) throw Error("corimp: the imputer is not fitted (call fit or load first)");
  return *network_;
}

float CorimpImputer::toAction(Index c, float standardised) const {
  return config_.bounds.clamp(outputDims_[static_cast<std::size_t>(c)], outputMean_[c] + outputStd_[c] * standardised);
}

bool CorimpImputer::fillsRow(const Eigen::Ref<const RowMask>& observed) const {
  return std::all_of(inputDims_.begin(), inputDims_.end(), [&](Index d) { return observed[d] != 0; });
}

MatrixF CorimpImputer::predict(const MatrixF& inputs) const {
  fittedNetwork();
  MatrixF outputs(inputs.rows(), static_cast<Index>(outputDims_.size()));
  const Index chunk = std::max(1, config_.training.batch);
  for (Index start = 0; start < inputs.rows(); start += chunk) {
    const Index rows = std::min(chunk, inputs.rows() - start);
    outputs.middleRows(start, rows) = network_->forward(inputs.middleRows(start, rows), nn::Mode::Eval);
  }
  return outputs;
}

void CorimpImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF&, const FitProgress& progress) {
  requireMaskShape(name(), actions, mask);
  if (config_.training.batch < 1 || config_.hidden < 1 || config_.training.max_epochs < 1) {
    throw Error("corimp: batch, hidden and max_epochs must be positive");
  }
  config_.bounds.requireDims(actions.cols(), name());
  requireObservedWithin(config_.bounds, actions, mask, name());
  // Eqs. (6), (7): a dim is missing if any row misses it, available if no row does. A row with nothing
  // observed (a real log's own gap) says nothing about which dims drop; a fallback fills it.
  actionDim_ = actions.cols();
  inputDims_.clear();
  outputDims_.clear();
  for (Index j = 0; j < actionDim_; ++j) {
    bool missing = false;
    for (Index i = 0; i < actions.rows() && !missing; ++i) missing = mask(i, j) == 0 && anyObserved(mask, i);
    (missing ? outputDims_ : inputDims_).push_back(j);
  }
  if (outputDims_.empty()) throw Error("corimp: no action dim has a missing entry, so there is nothing to learn");
  if (inputDims_.empty()) {
    throw Error("corimp: every action dim is missing in some row, so C_available (the model's input) is empty");
  }
  // Eq. (5): only complete rows train the model, split 70/15/15 at random.
  std::mt19937_64 rng(config_.seed);
  const CompleteRowSplit split = splitCompleteRows(name(), mask, rng);
  columnStats(actions, split.train, inputDims_, inputMean_, inputStd_);
  columnStats(actions, split.train, outputDims_, outputMean_, outputStd_);
  const auto inputs = [&](const std::vector<Index>& rows) {
    return gather(actions, rows, inputDims_, inputMean_, inputStd_);
  };
  const auto targets = [&](const std::vector<Index>& rows) {
    return gather(actions, rows, outputDims_, outputMean_, outputStd_);
  };
  const MatrixF trainX = inputs(split.train), trainY = targets(split.train);
  const MatrixF validationX = inputs(split.validation), validationY = targets(split.validation);

  nn::Mlp& net = network_.emplace(buildNetwork(rng()));
  nn::Mlp scratch = buildNetwork(0);
  const float delta = config_.training.huber_delta;
  MatrixF batchX(config_.training.batch, trainX.cols()), batchY(config_.training.batch, trainY.cols());
  EarlyStoppingTask task;
  task.train_rows = trainX.rows();
  task.train_batch = [&](const Index* order, Index rows) {
    for (Index r = 0; r < rows; ++r) {
      batchX.row(r) = trainX.row(order[r]);
      batchY.row(r) = trainY.row(order[r]);
    }
    const auto prediction = net.forward(batchX.topRows(rows), nn::Mode::Train);
    return static_cast<double>(nn::huberLoss(prediction, batchY.topRows(rows), delta, net.outputGradient()));
  };
  task.validation_loss = [&] { return static_cast<double>(nn::huberLoss(predict(validationX), validationY, delta)); };
  report_ = trainWithEarlyStopping(name(), config_.training, task, net, scratch, rng, progress);
  report_.validation_rows = static_cast<Index>(split.validation.size());
  report_.test_rows = static_cast<Index>(split.test.size());
  // in action units, as impute() fills them
  const MatrixF testPrediction = predict(inputs(split.test));
  double squared = 0;
  for (Index r = 0; r < testPrediction.rows(); ++r)
    for (Index c = 0; c < testPrediction.cols(); ++c) {
      const double error = toAction(c, testPrediction(r, c)) - actions(split.test[r], outputDims_[c]);
      squared += error * error;
    }
  report_.test_rmse = testPrediction.size() > 0 ? std::sqrt(squared / static_cast<double>(testPrediction.size())) : 0;
}

MatrixF CorimpImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF&) const {
  fittedNetwork();
  requireMaskShape(name(), actions, mask);
  requireActionDim(name(), actions, actionDim_);
  std::vector<Index> incomplete;
  for (Index i = 0; i < actions.rows(); ++i) {
    if ((mask.row(i).array() != 0).all()) continue;
    for (Index j : inputDims_) {
      if (mask(i, j) == 0) {
        throw Error("corimp: row " + std::to_string(i) + " misses action dim " + std::to_string(j) +
                    ", which the model takes as input (it was never missing in the fit data; inputs: " +
                    joinDims(inputDims_) + ")");
      }
    }
    incomplete.push_back(i);
  }
  MatrixF out = actions;
  const MatrixF predictions = predict(gather(actions, incomplete, inputDims_, inputMean_, inputStd_));
  for (std::size_t r = 0; r < incomplete.size(); ++r) {
    for (std::size_t c = 0; c < outputDims_.size(); ++c) {
      if (mask(incomplete[r], outputDims_[c]) == 0)
        out(incomplete[r], outputDims_[c]) = toAction(static_cast<Index>(c), predictions(r, static_cast<Index>(c)));
    }
  }
  return out;
}

void CorimpImputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                              const Eigen::Ref<const RowVectorF>&) const {
  fittedNetwork();
  if (row.size() != actionDim_ || observed.size() != actionDim_)
    throw Error("corimp: row has " + std::to_string(row.size()) + " dims (mask " + std::to_string(observed.size()) +
                "), the model was fitted on " + std::to_string(actionDim_));
  if ((observed.array() != 0).all()) return;
  rowInput_.resize(1, static_cast<Index>(inputDims_.size()));  // no-op after the first call
  for (std::size_t c = 0; c < inputDims_.size(); ++c) {
    if (!observed[inputDims_[c]]) {
      throw Error("corimp: the row misses action dim " + std::to_string(inputDims_[c]) +
                  ", which the model takes as input (inputs: " + joinDims(inputDims_) + ")");
    }
    const Index k = static_cast<Index>(c);
    rowInput_(0, k) = (row[inputDims_[c]] - inputMean_[k]) / inputStd_[k];
  }
  const auto prediction = network_->forward(rowInput_, nn::Mode::Eval);
  for (std::size_t c = 0; c < outputDims_.size(); ++c)
    if (!observed[outputDims_[c]])
      row[outputDims_[c]] = toAction(static_cast<Index>(c), prediction(0, static_cast<Index>(c)));
}

template <class Self, class Visit>
void CorimpImputer::forEachSavedSetting(Self& self, Visit&& visit) {
  auto& config = self.config_;
  auto& training = config.training;
  auto& report = self.report_;
  visit("hidden", config.hidden);
  visit("dropout", config.dropout);
  visit("learning_rate", training.learning_rate);
  visit("batch", training.batch);
  visit("huber_delta", training.huber_delta);
  visit("patience", training.patience);
  visit("max_epochs", training.max_epochs);
  visit("seed", config.seed);
  visit("epochs_trained", report.epochs);
  visit("best_epoch", report.best_epoch);
  visit("stopped_early", report.stopped_early);
  visit("best_validation_loss", report.best_validation_loss);
  visit("test_rmse", report.test_rmse);
  visit("train_rows", report.train_rows);
  visit("validation_rows", report.validation_rows);
  visit("test_rows", report.test_rows);
}

ModelState CorimpImputer::save() const {
  ModelState state;
  fittedNetwork().saveParameters(state);
  state.attributes["method"] = name();
  state.attributes["architecture"] = network_->describe();
  state.attributes["action_dim"] = std::to_string(actionDim_);
  state.attributes["input_dims"] = joinDims(inputDims_);
  state.attributes["output_dims"] = joinDims(outputDims_);
  state.arrays["input_mean"] = inputMean_;
  state.arrays["input_std"] = inputStd_;
  state.arrays["output_mean"] = outputMean_;
  state.arrays["output_std"] = outputStd_;
  saveBounds(state, config_.bounds);
  forEachSavedSetting(*this, [&state](const char* key, const auto& field) { saveSetting(state, key, field); });
  return state;
}

void CorimpImputer::load(const ModelState& state) {
  if (state.attribute("method") != name()) {
    throw Error("corimp: model file holds method '" + state.attribute("method") + "', not corimp");
  }
  actionDim_ = static_cast<int>(state.number("action_dim"));
  if (actionDim_ < 2) throw Error("corimp: model attribute 'action_dim' must be at least 2");
  inputDims_ = dimsAttribute(state, "input_dims", actionDim_);
  outputDims_ = dimsAttribute(state, "output_dims", actionDim_);
  std::vector<int> uses(static_cast<std::size_t>(actionDim_), 0);
  for (Index d : inputDims_) ++uses[d];
  for (Index d : outputDims_) ++uses[d];
  if (std::any_of(uses.begin(), uses.end(), [](int count) { return count != 1; })) {
    throw Error("corimp: model input_dims (" + joinDims(inputDims_) + ") and output_dims (" + joinDims(outputDims_) +
                ") must split the " + std::to_string(actionDim_) + " action dims");
  }
  const auto standardisation = [&](const char* key, std::size_t dims) {
    if (!state.arrays.count(key))
      throw Error(std::string("corimp: model has no '") + key +
                  "' array (a model from before the fit standardised its dims: fit it again)");
    return loadRow(state, key, static_cast<Index>(dims), std::string(key).find("std") != std::string::npos, name());
  };
  inputMean_ = standardisation("input_mean", inputDims_.size());
  inputStd_ = standardisation("input_std", inputDims_.size());
  outputMean_ = standardisation("output_mean", outputDims_.size());
  outputStd_ = standardisation("output_std", outputDims_.size());
  config_.bounds = loadBounds(state, name());
  config_.bounds.requireDims(actionDim_, name());
  report_ = CorimpTrainingReport{};
  forEachSavedSetting(*this, [&](const char* key, auto& field) { loadSetting(state, key, field, name()); });
  nn::Mlp net = buildNetwork(0);
  net.loadParameters(state);
  network_.emplace(std::move(net));
}

}  // namespace corimp
