#include "corimp/impute/context_corimp_imputer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "corimp/data/error.h"
#include "corimp/impute/complete_row_split.h"
#include "corimp/impute/mask_checks.h"
#include "saved_settings.h"

namespace corimp {
namespace {

using Index = Eigen::Index;

/// The missing sets of the incomplete rows with their frequencies: training masks are drawn from
/// them, so the model learns exactly the drop-outs this data has.
struct MaskSampler {
  std::vector<std::vector<std::uint8_t>> patterns;
  std::vector<double> cumulative;

  MaskSampler(const ActionMask& mask) {
    std::map<std::vector<std::uint8_t>, long> counts;
    for (Index i = 0; i < mask.rows(); ++i) {
      if ((mask.row(i).array() != 0).all()) continue;
      ++counts[std::vector<std::uint8_t>(mask.row(i).data(), mask.row(i).data() + mask.cols())];
    }
    double total = 0;
    for (const auto& [pattern, count] : counts) {
      patterns.push_back(pattern);
      cumulative.push_back(total += static_cast<double>(count));
    }
    for (double& c : cumulative) c /= total;
  }

  const std::uint8_t* draw(std::mt19937_64& rng) const {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    return patterns[std::min<std::size_t>(it - cumulative.begin(), patterns.size() - 1)].data();
  }
};

/// A batch of network inputs, targets and the mask each row was given.
struct Batch {
  MatrixF input, target;
  ActionMask mask;
};

/// Huber(delta) averaged over the entries the mask hid (the only ones the model must predict);
/// writes dLoss/dPrediction (zero on the shown entries) into `gradient` when it is non-null.
double maskedHuber(const Eigen::Ref<const MatrixF>& prediction, const Eigen::Ref<const MatrixF>& target,
                   const Eigen::Ref<const ActionMask>& mask, float delta, Eigen::Ref<MatrixF>* gradient) {
  double loss = 0;
  long hidden = 0;
  for (Index i = 0; i < prediction.rows(); ++i)
    for (Index j = 0; j < prediction.cols(); ++j) hidden += mask(i, j) == 0;
  const float scale = hidden > 0 ? 1.0f / static_cast<float>(hidden) : 0.0f;
  for (Index i = 0; i < prediction.rows(); ++i)
    for (Index j = 0; j < prediction.cols(); ++j) {
      float g = 0.0f;
      if (mask(i, j) == 0) {
        const float d = prediction(i, j) - target(i, j);
        const float a = std::abs(d);
        loss += a <= delta ? 0.5 * d * d : delta * (a - 0.5 * delta);
        g = (a <= delta ? d : (d > 0 ? delta : -delta)) * scale;
      }
      if (gradient) (*gradient)(i, j) = g;
    }
  return hidden > 0 ? loss / hidden : 0.0;
}

}  // namespace

ContextCorimpImputer::ContextCorimpImputer(const ContextCorimpConfig& config) : config_(config) {}

nn::Mlp ContextCorimpImputer::buildNetwork(std::uint64_t seed) const {
  nn::Mlp net(2 * actionDim_ + contextDim(), seed);
  net.linear(config_.hidden).relu();
  net.linear(config_.hidden).relu();
  net.linear(actionDim_).clamp(config_.action_low, config_.action_high);
  return net;
}

void ContextCorimpImputer::requireFitted() const {
  if (!network_) throw Error(name() + ": the imputer is not fitted (call fit or load first)");
}

void ContextCorimpImputer::encodeRow(const float* action, const std::uint8_t* mask, const float* context,
                                     float* input) const {
  // [a * m, m, (c - mean) / std]: a hidden entry reads 0 with mask bit 0, never the stale value.
  for (Index j = 0; j < actionDim_; ++j) {
    input[j] = mask[j] ? action[j] : 0.0f;
    input[actionDim_ + j] = mask[j] ? 1.0f : 0.0f;
  }
  for (Index k = 0; k < contextDim(); ++k)
    input[2 * actionDim_ + k] = (context[k] - contextMean_[k]) / contextStd_[k];
}

void ContextCorimpImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                 const FitProgress& progress) {
  requireMaskShape(name(), actions, mask);
  if (context.cols() > 0 && context.rows() != actions.rows())
    throw Error(name() + ": context has " + std::to_string(context.rows()) + " rows, actions have " +
                std::to_string(actions.rows()));
  if (!context.allFinite()) throw Error(name() + ": context holds NaN or inf");
  actionDim_ = actions.cols();
  const MaskSampler sampler(mask);
  if (sampler.patterns.empty()) throw Error(name() + ": no action entry is missing, so there is nothing to learn");
  std::mt19937_64 rng(config_.seed);
  const CompleteRowSplit split = splitCompleteRows(name(), mask, rng);

  // Standardise the context on the training rows (velocities and positions differ in scale by 10x).
  const Index k = context.cols();
  contextMean_ = RowVectorF::Zero(k);
  contextStd_ = RowVectorF::Ones(k);
  if (k > 0) {
    Eigen::Matrix<double, 1, Eigen::Dynamic> sum = Eigen::Matrix<double, 1, Eigen::Dynamic>::Zero(k), squares = sum;
    for (Index i : split.train) {
      const auto row = context.row(i).cast<double>();
      sum += row;
      squares += row.cwiseProduct(row);
    }
    const double n = static_cast<double>(split.train.size());
    for (Index c = 0; c < k; ++c) {
      const double mean = sum[c] / n;
      contextMean_[c] = static_cast<float>(mean);
      contextStd_[c] = static_cast<float>(std::sqrt(std::max(squares[c] / n - mean * mean, 0.0)) + 1e-3);
    }
  }

  const Index width = 2 * actionDim_ + k;
  const float* no_context = nullptr;
  const auto contextOf = [&](Index i) { return k > 0 ? context.row(i).data() : no_context; };
  // Validation and test rows get one fixed draw of masks, so their losses compare across epochs.
  const auto fixedBatch = [&](const std::vector<Index>& rows) {
    Batch b{MatrixF(rows.size(), width), MatrixF(rows.size(), actionDim_), ActionMask(rows.size(), actionDim_)};
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::uint8_t* m = sampler.draw(rng);
      std::copy(m, m + actionDim_, b.mask.row(r).data());
      b.target.row(r) = actions.row(rows[r]);
      encodeRow(actions.row(rows[r]).data(), m, contextOf(rows[r]), b.input.row(r).data());
    }
    return b;
  };
  const Batch validation = fixedBatch(split.validation);
  const Batch test = fixedBatch(split.test);

  nn::Mlp& net = network_.emplace(buildNetwork(rng()));
  nn::Mlp scratch = buildNetwork(0);
  const float delta = config_.training.huber_delta;
  const Index batchRows = std::max(1, config_.training.batch);
  Batch batch{MatrixF(batchRows, width), MatrixF(batchRows, actionDim_), ActionMask(batchRows, actionDim_)};
  EarlyStoppingTask task;
  task.train_rows = static_cast<Index>(split.train.size());
  task.train_batch = [&](const Index* order, Index rows) {
    for (Index r = 0; r < rows; ++r) {
      const Index i = split.train[order[r]];
      const std::uint8_t* m = sampler.draw(rng);  // a fresh mask every time a row is seen
      std::copy(m, m + actionDim_, batch.mask.row(r).data());
      batch.target.row(r) = actions.row(i);
      encodeRow(actions.row(i).data(), m, contextOf(i), batch.input.row(r).data());
    }
    const auto prediction = net.forward(batch.input.topRows(rows), nn::Mode::Train);
    Eigen::Ref<MatrixF> gradient = net.outputGradient();
    return maskedHuber(prediction, batch.target.topRows(rows), batch.mask.topRows(rows), delta, &gradient);
  };
  task.validation_loss = [&] {
    double loss = 0;
    for (Index start = 0; start < validation.input.rows(); start += batchRows) {
      const Index rows = std::min(batchRows, validation.input.rows() - start);
      loss += rows * maskedHuber(net.forward(validation.input.middleRows(start, rows), nn::Mode::Eval),
                                 validation.target.middleRows(start, rows), validation.mask.middleRows(start, rows),
                                 delta, nullptr);
    }
    return loss / static_cast<double>(validation.input.rows());
  };
  FitReport& common = report_;  // the part every learned imputer reports
  common = trainWithEarlyStopping(name(), config_.training, task, net, scratch, rng, progress);
  report_.validation_rows = static_cast<Index>(split.validation.size());
  report_.test_rows = static_cast<Index>(split.test.size());
  report_.mask_patterns = static_cast<int>(sampler.patterns.size());

  double squared = 0;
  long hidden = 0;
  for (Index start = 0; start < test.input.rows(); start += batchRows) {
    const Index rows = std::min(batchRows, test.input.rows() - start);
    const auto prediction = net.forward(test.input.middleRows(start, rows), nn::Mode::Eval);
    for (Index r = 0; r < rows; ++r)
      for (Index j = 0; j < actionDim_; ++j)
        if (test.mask(start + r, j) == 0) {
          const double d = prediction(r, j) - test.target(start + r, j);
          squared += d * d;
          ++hidden;
        }
  }
  report_.test_rmse = hidden > 0 ? std::sqrt(squared / hidden) : 0.0;
}

MatrixF ContextCorimpImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const {
  requireFitted();
  requireMaskShape(name(), actions, mask);
  requireActionDim(name(), actions, actionDim_);
  if (context.cols() != contextDim() || (contextDim() > 0 && context.rows() != actions.rows()))
    throw Error(name() + ": context is " + std::to_string(context.rows()) + " x " + std::to_string(context.cols()) +
                ", the model was fitted with " + std::to_string(contextDim()) + " context columns per action row");
  std::vector<Index> incomplete;
  for (Index i = 0; i < actions.rows(); ++i)
    if (!(mask.row(i).array() != 0).all()) incomplete.push_back(i);
  MatrixF out = actions;
  const Index batchRows = std::max(1, config_.training.batch);
  MatrixF input(batchRows, 2 * actionDim_ + contextDim());
  for (std::size_t start = 0; start < incomplete.size(); start += batchRows) {
    const Index rows = std::min<Index>(batchRows, static_cast<Index>(incomplete.size() - start));
    for (Index r = 0; r < rows; ++r) {
      const Index i = incomplete[start + r];
      encodeRow(actions.row(i).data(), mask.row(i).data(), contextDim() > 0 ? context.row(i).data() : nullptr,
                input.row(r).data());
    }
    const auto prediction = network_->forward(input.topRows(rows), nn::Mode::Eval);
    for (Index r = 0; r < rows; ++r) {
      const Index i = incomplete[start + r];
      for (Index j = 0; j < actionDim_; ++j)
        if (mask(i, j) == 0) out(i, j) = prediction(r, j);
    }
  }
  return out;
}

void ContextCorimpImputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                                     const Eigen::Ref<const RowVectorF>& context) const {
  requireFitted();
  if (row.size() != actionDim_ || observed.size() != actionDim_ || context.size() != contextDim())
    throw Error(name() + ": a row of " + std::to_string(row.size()) + " actions and " +
                std::to_string(context.size()) + " context values, the model takes " + std::to_string(actionDim_) +
                " and " + std::to_string(contextDim()));
  rowInput_.resize(1, 2 * actionDim_ + contextDim());  // no-op after the first call
  encodeRow(row.data(), observed.data(), context.data(), rowInput_.data());
  const auto prediction = network_->forward(rowInput_, nn::Mode::Eval);
  for (Index j = 0; j < actionDim_; ++j)
    if (!observed[j]) row[j] = prediction(0, j);
}

std::optional<FitReport> ContextCorimpImputer::fitReport() const {
  FitReport report = report_;
  report.details = {{"mask_patterns", report_.mask_patterns}, {"context_columns", static_cast<double>(contextDim())}};
  return report;
}

template <class Self, class Visit>
void ContextCorimpImputer::forEachSavedSetting(Self& self, Visit&& visit) {
  auto& config = self.config_;
  auto& training = config.training;
  auto& report = self.report_;
  visit("seed", config.seed);
  visit("hidden", config.hidden);
  visit("action_low", config.action_low);
  visit("action_high", config.action_high);
  visit("learning_rate", training.learning_rate);
  visit("batch", training.batch);
  visit("huber_delta", training.huber_delta);
  visit("patience", training.patience);
  visit("epochs_trained", report.epochs);
  visit("best_epoch", report.best_epoch);
  visit("best_validation_loss", report.best_validation_loss);
  visit("test_rmse", report.test_rmse);
  visit("mask_patterns", report.mask_patterns);
}

ModelState ContextCorimpImputer::save() const {
  requireFitted();
  ModelState state;
  network_->saveParameters(state);
  if (contextDim() > 0) {
    state.arrays["context_mean"] = contextMean_;
    state.arrays["context_std"] = contextStd_;
  }
  state.attributes["method"] = name();
  state.attributes["architecture"] = network_->describe();
  state.setNumber("action_dim", static_cast<double>(actionDim_));
  state.setNumber("context_dim", static_cast<double>(contextDim()));
  forEachSavedSetting(*this, [&state](const char* key, const auto& field) { saveSetting(state, key, field); });
  return state;
}

void ContextCorimpImputer::load(const ModelState& state) {
  if (state.attribute("method") != name())
    throw Error(name() + ": model file holds method '" + state.attribute("method") + "'");
  actionDim_ = static_cast<Index>(state.number("action_dim"));
  const Index k = static_cast<Index>(state.number("context_dim"));
  if (actionDim_ < 1 || k < 0) throw Error(name() + ": model has bad action_dim / context_dim attributes");
  contextMean_ = k > 0 ? RowVectorF(state.array("context_mean").row(0)) : RowVectorF();
  contextStd_ = k > 0 ? RowVectorF(state.array("context_std").row(0)) : RowVectorF();
  if (contextMean_.size() != k || contextStd_.size() != k)
    throw Error(name() + ": model context_mean / context_std do not have context_dim columns");
  report_ = ContextCorimpReport{};
  forEachSavedSetting(*this, [&](const char* key, auto& field) { loadSetting(state, key, field, name()); });
  nn::Mlp net = buildNetwork(0);
  net.loadParameters(state);
  network_.emplace(std::move(net));
}

}  // namespace corimp
