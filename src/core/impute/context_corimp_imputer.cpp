#include "corimp/impute/context_corimp_imputer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "corimp/data/error.h"
#include "corimp/impute/complete_row_split.h"
#include "corimp/impute/mask_checks.h"
#include "masked_targets.h"
#include "mean_and_std.h"
#include "saved_settings.h"

namespace corimp {
namespace {

using Index = Eigen::Index;

/// The smallest sigma an ensemble reports: where every member clamps to an action bound their spread is
/// exactly 0, and a 0 would make the calibration scale (and the claimed certainty) unbounded.
constexpr float kMinEnsembleStd = 1e-3f;
/// networks a model file may hold (a bound for corrupted files, far above any useful ensemble)
constexpr int kMaxMembers = 64;
/// folds of the cross-fitted variance targets under several mean networks: two networks on half the rows each
/// cost about as much as one more mean network
constexpr int kVarianceFolds = 2;

/// The factor c for sigma that brings the shares of `standardised` (|residual| / sigma) within c and 2c
/// nearest to a Gaussian's 68.3% and 95.4% (least squares over a log grid from 0.05 to 20). The errors of
/// a learned imputer are heavier-tailed than a Gaussian: the maximum-likelihood scale (unit variance)
/// then puts 80%+ of them within 1 sigma, so coverage is what the scale is fitted to.
double coverageMatchingScale(std::vector<double> standardised) {
  if (standardised.empty()) return 1.0;
  std::sort(standardised.begin(), standardised.end());
  const double n = static_cast<double>(standardised.size());
  const auto within = [&](double bound) {
    return static_cast<double>(std::upper_bound(standardised.begin(), standardised.end(), bound) -
                               standardised.begin()) /
           n;
  };
  double best = 1.0, bestError = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 400; ++k) {
    const double c = 0.05 * std::pow(400.0, k / 400.0);
    const double e1 = within(c) - 0.6827, e2 = within(2 * c) - 0.9545;
    if (e1 * e1 + e2 * e2 < bestError) {
      bestError = e1 * e1 + e2 * e2;
      best = c;
    }
  }
  return best;
}

/// A batch of network inputs, targets (0 outside the loss mask) and the entries the loss covers.
struct Batch {
  MatrixF input, target;
  ActionMask loss;

  Batch(Index rows, Index width, Index actionDim)
      : input(rows, width), target(rows, actionDim), loss(rows, actionDim) {}
};

}  // namespace

const std::vector<std::string>& uncertaintyNames() {
  static const std::vector<std::string> names = {"none", "gaussian", "ensemble"};
  return names;
}

Uncertainty parseUncertainty(const std::string& name) {
  const auto& names = uncertaintyNames();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw Error("uncertainty '" + name + "': expected none, gaussian or ensemble");
  return static_cast<Uncertainty>(it - names.begin());
}

ContextCorimpImputer::ContextCorimpImputer(const ContextCorimpConfig& config) : config_(config) {}

nn::Mlp ContextCorimpImputer::buildNetwork(std::uint64_t seed) const {
  nn::Mlp net(inputWidth(), seed);
  net.linear(config_.hidden).relu();
  net.linear(config_.hidden).relu();
  net.linear(actionDim_);  // standardised actions; toAction turns them into action units and clamps
  return net;
}

nn::Mlp ContextCorimpImputer::buildVarianceNetwork(std::uint64_t seed) const {
  nn::Mlp net(inputWidth(), seed);
  net.linear(config_.hidden).relu();
  net.linear(config_.hidden).relu();
  net.linear(actionDim_);  // log-variances, read through boundedLogVariance
  return net;
}

void ContextCorimpImputer::requireFitted() const {
  if (networks_.empty()) throw Error(name() + ": the imputer is not fitted (call fit or load first)");
}

void ContextCorimpImputer::encodeRow(const float* action, const std::uint8_t* mask, const float* context,
                                     float* input) const {
  // [a * m, m, (c - mean) / std], a standardised: a hidden entry reads 0 with mask bit 0, never the stale value.
  for (Index j = 0; j < actionDim_; ++j) {
    input[j] = mask[j] ? (action[j] - actionMean_[j]) / actionStd_[j] : 0.0f;
    input[actionDim_ + j] = mask[j] ? 1.0f : 0.0f;
  }
  for (Index k = 0; k < featureDim(); ++k)
    input[2 * actionDim_ + k] = (feature(context, k) - contextMean_[k]) / contextStd_[k];
}

float ContextCorimpImputer::feature(const float* context, Index c) const {
  if (c < contextDim_) return context[c];
  const Index half = contextDim_ / 2, k = c - contextDim_;
  return context[half + k] - context[k];  // s' - s
}

void ContextCorimpImputer::predict(const Eigen::Ref<const MatrixF>& input, Eigen::Ref<MatrixF> mean,
                                   Eigen::Ref<MatrixF>* std) const {
  if (networks_.size() == 1) {
    mean = networks_.front().forward(input, nn::Mode::Eval);
  } else {  // an ensemble: the mean of the means and their spread (Welford's updates: no cancellation)
    for (std::size_t k = 0; k < networks_.size(); ++k) {
      const auto out = networks_[k].forward(input, nn::Mode::Eval);
      if (k == 0) {
        mean = out;
        if (std) std->setZero();
        continue;
      }
      const float weight = 1.0f / static_cast<float>(k + 1);
      for (Index i = 0; i < input.rows(); ++i)
        for (Index j = 0; j < actionDim_; ++j) {
          const float delta = out(i, j) - mean(i, j);
          mean(i, j) += weight * delta;
          if (std) (*std)(i, j) += delta * (out(i, j) - mean(i, j));
        }
    }
    if (std) *std = (*std / static_cast<float>(networks_.size())).cwiseSqrt().cwiseMax(kMinEnsembleStd);
  }
  if (!std) return;
  if (variance_) {
    const auto logVariance = variance_->forward(input, nn::Mode::Eval);
    for (Index i = 0; i < input.rows(); ++i)
      for (Index j = 0; j < actionDim_; ++j) (*std)(i, j) = std::exp(0.5f * boundedLogVariance(logVariance(i, j)));
  }
  *std *= static_cast<float>(report_.std_scale);
}

void ContextCorimpImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                 const FitProgress& progress) {
  requireMaskShape(name(), actions, mask);
  if (context.cols() > 0 && context.rows() != actions.rows())
    throw Error(name() + ": context has " + std::to_string(context.rows()) + " rows, actions have " +
                std::to_string(actions.rows()));
  if (!context.allFinite()) throw Error(name() + ": context holds NaN or inf");
  if (config_.uncertainty == Uncertainty::Ensemble && config_.ensemble_members < 2)
    throw Error(name() + ": an ensemble needs at least 2 members, got " + std::to_string(config_.ensemble_members));
  if (config_.mean_networks < 1 || config_.mean_networks > kMaxMembers)
    throw Error(name() + ": mean_networks must be 1 to " + std::to_string(kMaxMembers) + ", got " +
                std::to_string(config_.mean_networks));
  actionDim_ = actions.cols();
  config_.bounds.requireDims(actionDim_, name());
  requireObservedWithin(config_.bounds, actions, mask, name());
  const MaskSampler sampler(mask);
  if (sampler.empty()) throw Error(name() + ": no action entry is missing, so there is nothing to learn");
  std::mt19937_64 rng(config_.seed);
  const CompleteRowSplit split =
      config_.partial_rows ? splitObservedRows(name(), mask, rng) : splitCompleteRows(name(), mask, rng);
  const TrainingMasks masks(sampler, config_.partial_rows, actionDim_);

  contextDim_ = context.cols();
  if (config_.transition_deltas && (contextDim_ == 0 || contextDim_ % 2 != 0))
    throw Error(name() + ": transition deltas need a transition context (s, s'), an even number of columns; got " +
                std::to_string(contextDim_));
  // Standardise the features on the training rows (velocities and positions differ in scale by 10x).
  const Index k = contextDim_ + (config_.transition_deltas ? contextDim_ / 2 : 0);
  contextMean_ = RowVectorF::Zero(k);
  contextStd_ = RowVectorF::Ones(k);
  if (k > 0) {
    Eigen::Matrix<double, 1, Eigen::Dynamic> sum = Eigen::Matrix<double, 1, Eigen::Dynamic>::Zero(k), squares = sum;
    for (Index i : split.train) {
      for (Index c = 0; c < k; ++c) {
        const double value = feature(context.row(i).data(), c);
        sum[c] += value;
        squares[c] += value * value;
      }
    }
    const double n = static_cast<double>(split.train.size());
    for (Index c = 0; c < k; ++c) {
      const double mean = sum[c] / n;
      contextMean_[c] = static_cast<float>(mean);
      contextStd_[c] = static_cast<float>(std::sqrt(std::max(squares[c] / n - mean * mean, 0.0)) + 1e-3);
    }
  }

  // Standardise the actions on the training rows' observed entries (a robot's torques span tens of Nm).
  actionMean_.resize(actionDim_);
  actionStd_.resize(actionDim_);
  for (Index j = 0; j < actionDim_; ++j)
    std::tie(actionMean_[j], actionStd_[j]) = meanAndStd([&](auto&& add) {
      for (Index i : split.train)
        if (mask(i, j)) add(actions(i, j));
    });

  const Index width = inputWidth();
  const float* no_context = nullptr;
  const auto contextOf = [&](Index i) { return contextDim_ > 0 ? context.row(i).data() : no_context; };
  // Row r of `b` from data row i with fresh masks; the target holds only the entries the loss covers,
  // so a missing entry's stored value (whatever it is) is never read.
  std::vector<std::uint8_t> inputMask(static_cast<std::size_t>(actionDim_));
  const auto encodeTrainingRow = [&](Index i, Batch& b, Index r, bool heldOut) {
    masks.draw(mask.row(i).data(), rng, inputMask.data(), b.loss.row(r).data(), heldOut);
    for (Index j = 0; j < actionDim_; ++j)
      b.target(r, j) = b.loss(r, j) ? (actions(i, j) - actionMean_[j]) / actionStd_[j] : 0.0f;
    encodeRow(actions.row(i).data(), inputMask.data(), contextOf(i), b.input.row(r).data());
  };
  // Validation and test rows get one fixed draw of masks, so their losses compare across epochs.
  const auto fixedBatch = [&](const std::vector<Index>& rows) {
    Batch b(static_cast<Index>(rows.size()), width, actionDim_);
    for (std::size_t r = 0; r < rows.size(); ++r) encodeTrainingRow(rows[r], b, static_cast<Index>(r), true);
    return b;
  };
  const Batch validation = fixedBatch(split.validation);
  const Batch test = fixedBatch(split.test);

  nn::Mlp scratch = buildNetwork(0);
  const float delta = config_.training.huber_delta;
  const bool uncertain = config_.uncertainty != Uncertainty::None;
  const Index batchRows = std::max(1, config_.training.batch);
  Batch batch(batchRows, width, actionDim_);
  MatrixF mean(batchRows, actionDim_), sigma(batchRows, actionDim_);
  // The validation Huber loss of networks_' mean: what early stopping watches.
  const auto validationLoss = [&] {
    double loss = 0;
    for (Index start = 0; start < validation.input.rows(); start += batchRows) {
      const Index rows = std::min(batchRows, validation.input.rows() - start);
      predict(validation.input.middleRows(start, rows), mean.topRows(rows), nullptr);
      loss += rows * maskedHuber(mean.topRows(rows), validation.target.middleRows(start, rows),
                                 validation.loss.middleRows(start, rows), delta, nullptr);
    }
    return loss / static_cast<double>(validation.input.rows());
  };

  // Mean networks train one after another, each alone in networks_ (so early stopping watches its own) on `rows`.
  report_ = ContextCorimpReport{};
  variance_.reset();
  const auto fitMeanNetwork = [&](const std::vector<Index>& trainRows) {
    networks_.clear();
    nn::Mlp& net = networks_.emplace_back(buildNetwork(rng()));
    EarlyStoppingTask task;
    task.train_rows = static_cast<Index>(trainRows.size());
    task.train_batch = [&](const Index* order, Index rows) {
      for (Index r = 0; r < rows; ++r) encodeTrainingRow(trainRows[order[r]], batch, r, false);  // fresh masks
      const auto prediction = net.forward(batch.input.topRows(rows), nn::Mode::Train);
      Eigen::Ref<MatrixF> gradient = net.outputGradient();
      return maskedHuber(prediction, batch.target.topRows(rows), batch.loss.topRows(rows), delta, &gradient);
    };
    task.validation_loss = validationLoss;
    return trainWithEarlyStopping(name(), config_.training, task, net, scratch, rng, progress);
  };
  FitReport& common = report_;                     // the part every learned imputer reports: the first network's fit
  const auto addFit = [&](const FitReport& fit) {  // a later network's epochs and time
    report_.epochs += fit.epochs;
    report_.train_seconds += fit.train_seconds;
    report_.stop_requested = fit.stop_requested;  // the members trained so far are the mean
  };
  std::vector<nn::Mlp> trained;
  for (int member = 0; member < members() && !report_.stop_requested; ++member) {
    const FitReport fit = fitMeanNetwork(split.train);
    trained.push_back(std::move(networks_.front()));
    if (member == 0)
      common = fit;
    else
      addFit(fit);
  }

  // Under several mean networks, the variance network learns cross-fitted errors: kVarianceFolds more networks
  // each leave out one fold of the training rows (position mod kVarianceFolds), and each row's error is the one of
  // the network that never saw it. The mean of several networks fits its own training rows far closer than new
  // ones, and a variance network learning those residuals learns errors too small and too even (walker2d-medium:
  // 73% / 88% within 1 / 2 sigma). Their mean alone fills the entries; the fold networks are dropped.
  const bool crossFitted = config_.uncertainty == Uncertainty::Gaussian && trained.size() > 1;
  std::vector<nn::Mlp> foldNetworks;
  const auto foldOf = [](Index position) { return static_cast<int>(position % kVarianceFolds); };
  for (int fold = 0; crossFitted && fold < kVarianceFolds && !report_.stop_requested; ++fold) {
    std::vector<Index> rows;
    for (std::size_t r = 0; r < split.train.size(); ++r)
      if (foldOf(static_cast<Index>(r)) != fold) rows.push_back(split.train[r]);
    addFit(fitMeanNetwork(rows));
    foldNetworks.push_back(std::move(networks_.front()));
  }
  networks_ = std::move(trained);

  if (config_.uncertainty == Uncertainty::Gaussian && !report_.stop_requested) {
    // The variance network learns the size of the (fixed) mean's errors on fresh masks; cross-fitted, of each
    // row's error from the network that left it out.
    nn::Mlp& net = variance_.emplace(buildVarianceNetwork(rng()));
    nn::Mlp varianceScratch = buildVarianceNetwork(0);
    MatrixF residual(batchRows, actionDim_), fixedMean(batchRows, actionDim_);
    std::vector<int> batchFolds(static_cast<std::size_t>(batchRows), 0);
    const auto outOfFoldResidual = [&](const Eigen::Ref<const MatrixF>& input, const Eigen::Ref<const MatrixF>& target,
                                       Index rows) {
      for (int k = 0; k < kVarianceFolds; ++k) {
        const auto out = foldNetworks[static_cast<std::size_t>(k)].forward(input, nn::Mode::Eval);
        for (Index r = 0; r < rows; ++r)
          if (batchFolds[static_cast<std::size_t>(r)] == k) residual.row(r) = target.row(r) - out.row(r);
      }
      return residual.topRows(rows);
    };
    const auto residualOf = [&](const Eigen::Ref<const MatrixF>& input, const Eigen::Ref<const MatrixF>& target,
                                Index rows) {
      predict(input, fixedMean.topRows(rows), nullptr);  // the mean of every mean network
      residual.topRows(rows) = target - fixedMean.topRows(rows);
      return residual.topRows(rows);
    };
    EarlyStoppingTask task;
    task.train_rows = static_cast<Index>(split.train.size());
    task.train_batch = [&](const Index* order, Index rows) {
      for (Index r = 0; r < rows; ++r) {
        encodeTrainingRow(split.train[order[r]], batch, r, false);
        batchFolds[static_cast<std::size_t>(r)] = foldOf(order[r]);
      }
      const auto r = crossFitted ? outOfFoldResidual(batch.input.topRows(rows), batch.target.topRows(rows), rows)
                                 : residualOf(batch.input.topRows(rows), batch.target.topRows(rows), rows);
      const auto logVariance = net.forward(batch.input.topRows(rows), nn::Mode::Train);
      Eigen::Ref<MatrixF> gradient = net.outputGradient();
      return varianceNll(logVariance, r, batch.loss.topRows(rows), &gradient);
    };
    task.validation_loss = [&] {
      double loss = 0;
      for (Index start = 0; start < validation.input.rows(); start += batchRows) {
        const Index rows = std::min(batchRows, validation.input.rows() - start);
        const auto input = validation.input.middleRows(start, rows);
        const auto r = residualOf(input, validation.target.middleRows(start, rows), rows);
        loss +=
            rows * varianceNll(net.forward(input, nn::Mode::Eval), r, validation.loss.middleRows(start, rows), nullptr);
      }
      return loss / static_cast<double>(validation.input.rows());
    };
    const FitReport fit =
        trainWithEarlyStopping(name() + " variance", config_.training, task, net, varianceScratch, rng, progress);
    report_.variance_epochs = fit.epochs;
    report_.variance_validation_nll = fit.best_validation_loss;
    report_.train_seconds += fit.train_seconds;
    report_.stop_requested = fit.stop_requested;
  }
  if (networks_.size() > 1) {
    report_.best_validation_loss = validationLoss();
    report_.rows_per_second = report_.train_seconds > 0.0
                                  ? static_cast<double>(report_.epochs) * split.train.size() / report_.train_seconds
                                  : 0.0;
  }
  report_.validation_rows = static_cast<Index>(split.validation.size());
  report_.test_rows = static_cast<Index>(split.test.size());
  report_.mask_patterns = sampler.size();

  // Calibrate sigma on the validation split: the scale that gives its standardised residuals unit variance.
  const auto visitHidden = [&](const Batch& b, auto&& visit) {
    for (Index start = 0; start < b.input.rows(); start += batchRows) {
      const Index rows = std::min(batchRows, b.input.rows() - start);
      Eigen::Ref<MatrixF> sigmaRows = sigma.topRows(rows);
      predict(b.input.middleRows(start, rows), mean.topRows(rows), uncertain ? &sigmaRows : nullptr);
      for (Index r = 0; r < rows; ++r)
        for (Index j = 0; j < actionDim_; ++j)
          if (b.loss(start + r, j)) visit(mean(r, j) - b.target(start + r, j), uncertain ? sigma(r, j) : 0.0f, j);
    }
  };
  if (uncertain) {
    std::vector<double> standardised;  // |residual| / sigma
    visitHidden(validation, [&](double residual, double s, Index) {
      standardised.push_back(std::abs(residual) / std::max(s, 1e-12));
    });
    report_.std_scale = coverageMatchingScale(std::move(standardised));
  }
  double squared = 0;
  long hidden = 0, within1 = 0, within2 = 0;
  visitHidden(test, [&](double residual, double s, Index j) {
    squared += residual * residual * actionStd_[j] * actionStd_[j];  // in action units
    ++hidden;
    within1 += std::abs(residual) <= s;
    within2 += std::abs(residual) <= 2 * s;
  });
  report_.test_rmse = hidden > 0 ? std::sqrt(squared / hidden) : 0.0;
  if (uncertain && hidden > 0) {
    report_.test_within_1std = static_cast<double>(within1) / hidden;
    report_.test_within_2std = static_cast<double>(within2) / hidden;
  }
}

MatrixF ContextCorimpImputer::fill(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                   MatrixF* std) const {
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
  if (std) *std = MatrixF::Zero(actions.rows(), actions.cols());
  const Index batchRows = std::max(1, config_.training.batch);
  MatrixF input(batchRows, inputWidth()), mean(batchRows, actionDim_), sigma(batchRows, actionDim_);
  for (std::size_t start = 0; start < incomplete.size(); start += batchRows) {
    const Index rows = std::min<Index>(batchRows, static_cast<Index>(incomplete.size() - start));
    for (Index r = 0; r < rows; ++r) {
      const Index i = incomplete[start + r];
      encodeRow(actions.row(i).data(), mask.row(i).data(), contextDim() > 0 ? context.row(i).data() : nullptr,
                input.row(r).data());
    }
    Eigen::Ref<MatrixF> sigmaRows = sigma.topRows(rows);
    predict(input.topRows(rows), mean.topRows(rows), std ? &sigmaRows : nullptr);
    for (Index r = 0; r < rows; ++r) {
      const Index i = incomplete[start + r];
      for (Index j = 0; j < actionDim_; ++j)
        if (mask(i, j) == 0) {
          out(i, j) = toAction(j, mean(r, j));
          if (std) (*std)(i, j) = actionStd_[j] * sigma(r, j);
        }
    }
  }
  return out;
}

MatrixF ContextCorimpImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const {
  return fill(actions, mask, context, nullptr);
}

MatrixF ContextCorimpImputer::imputeWithStd(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                            MatrixF& std) const {
  if (!givesStd()) return Imputer::imputeWithStd(actions, mask, context, std);  // its error
  return fill(actions, mask, context, &std);
}

void ContextCorimpImputer::fillRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                                   const Eigen::Ref<const RowVectorF>& context, Eigen::Ref<RowVectorF>* std) const {
  requireFitted();
  if (row.size() != actionDim_ || observed.size() != actionDim_ || context.size() != contextDim() ||
      (std && (*std).size() != actionDim_))
    throw Error(name() + ": a row of " + std::to_string(row.size()) + " actions and " + std::to_string(context.size()) +
                " context values, the model takes " + std::to_string(actionDim_) + " and " +
                std::to_string(contextDim()));
  // no-ops after the first call
  rowInput_.resize(1, inputWidth());
  rowMean_.resize(1, actionDim_);
  rowStd_.resize(1, actionDim_);
  encodeRow(row.data(), observed.data(), context.data(), rowInput_.data());
  Eigen::Ref<MatrixF> sigma = rowStd_;
  predict(rowInput_, rowMean_, std ? &sigma : nullptr);
  for (Index j = 0; j < actionDim_; ++j) {
    if (!observed[j]) row[j] = toAction(j, rowMean_(0, j));
    if (std) (*std)[j] = observed[j] ? 0.0f : actionStd_[j] * rowStd_(0, j);
  }
}

void ContextCorimpImputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                                     const Eigen::Ref<const RowVectorF>& context) const {
  fillRow(row, observed, context, nullptr);
}

void ContextCorimpImputer::imputeRowWithStd(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                                            const Eigen::Ref<const RowVectorF>& context,
                                            Eigen::Ref<RowVectorF> std) const {
  if (!givesStd()) return Imputer::imputeRowWithStd(row, observed, context, std);  // its error
  fillRow(row, observed, context, &std);
}

std::optional<FitReport> ContextCorimpImputer::fitReport() const {
  FitReport report = report_;
  report.details = {{"mask_patterns", report_.mask_patterns}, {"context_columns", static_cast<double>(contextDim())}};
  if (givesStd())
    report.details.insert(report.details.end(), {{"members", static_cast<double>(networks_.size())},
                                                 {"variance_epochs", static_cast<double>(report_.variance_epochs)},
                                                 {"std_scale", report_.std_scale},
                                                 {"test_within_1std", report_.test_within_1std},
                                                 {"test_within_2std", report_.test_within_2std}});
  return report;
}

template <class Self, class Visit>
void ContextCorimpImputer::forEachSavedSetting(Self& self, Visit&& visit) {
  auto& config = self.config_;
  auto& training = config.training;
  auto& report = self.report_;
  visit("seed", config.seed);
  visit("hidden", config.hidden);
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

namespace {

/// "member<k>/" for the k-th network of an ensemble; the first one's arrays carry no prefix, so a
/// single network's file reads as before ensembles existed.
std::string memberPrefix(std::size_t k) { return k == 0 ? "" : "member" + std::to_string(k) + "/"; }

}  // namespace

ModelState ContextCorimpImputer::save() const {
  requireFitted();
  ModelState state;
  for (std::size_t m = 0; m < networks_.size(); ++m) networks_[m].saveParameters(state, memberPrefix(m));
  if (variance_) variance_->saveParameters(state, "variance/");
  if (featureDim() > 0) {
    state.arrays["context_mean"] = contextMean_;
    state.arrays["context_std"] = contextStd_;
  }
  state.arrays["action_mean"] = actionMean_;
  state.arrays["action_std"] = actionStd_;
  saveBounds(state, config_.bounds);
  state.attributes["method"] = name();
  state.attributes["architecture"] = networks_.front().describe();
  state.setNumber("action_dim", static_cast<double>(actionDim_));
  state.setNumber("context_dim", static_cast<double>(contextDim()));
  forEachSavedSetting(*this, [&state](const char* key, const auto& field) { saveSetting(state, key, field); });
  // Written only with uncertainty or several mean networks, so the files of the others stay as they were.
  if (givesStd() || networks_.size() > 1) saveSetting(state, "members", static_cast<int>(networks_.size()));
  if (givesStd()) {
    state.attributes["uncertainty"] = uncertaintyNames()[static_cast<std::size_t>(config_.uncertainty)];
    saveSetting(state, "std_scale", report_.std_scale);
    saveSetting(state, "test_within_1std", report_.test_within_1std);
    saveSetting(state, "test_within_2std", report_.test_within_2std);
    saveSetting(state, "variance_epochs", report_.variance_epochs);
    saveSetting(state, "variance_validation_nll", report_.variance_validation_nll);
  }
  if (config_.partial_rows) saveSetting(state, "partial_rows", true);
  if (config_.transition_deltas) saveSetting(state, "transition_deltas", true);
  return state;
}

void ContextCorimpImputer::load(const ModelState& state) {
  if (state.attribute("method") != name())
    throw Error(name() + ": model file holds method '" + state.attribute("method") + "'");
  actionDim_ = static_cast<Index>(state.number("action_dim"));
  const Index k = static_cast<Index>(state.number("context_dim"));
  if (actionDim_ < 1 || k < 0) throw Error(name() + ": model has bad action_dim / context_dim attributes");
  config_.transition_deltas = state.attributes.count("transition_deltas") > 0;
  if (config_.transition_deltas && (k == 0 || k % 2 != 0))
    throw Error(name() + ": model has transition_deltas but an odd or zero context_dim");
  const Index features = k + (config_.transition_deltas ? k / 2 : 0);
  contextMean_ = features > 0 ? RowVectorF(state.array("context_mean").row(0)) : RowVectorF();
  contextStd_ = features > 0 ? RowVectorF(state.array("context_std").row(0)) : RowVectorF();
  if (contextMean_.size() != features || contextStd_.size() != features)
    throw Error(name() + ": model context_mean / context_std do not have " + std::to_string(features) +
                " columns (context_dim" + (config_.transition_deltas ? " and its s' - s" : "") + ")");
  contextDim_ = k;
  for (const char* key : {"action_mean", "action_std"})
    if (!state.arrays.count(key))
      throw Error(name() + ": model has no '" + key +
                  "' array (a model from before the fit standardised the actions: fit it again)");
  actionMean_ = state.array("action_mean").row(0);
  actionStd_ = state.array("action_std").row(0);
  if (state.array("action_mean").rows() != 1 || actionMean_.size() != actionDim_ || actionStd_.size() != actionDim_ ||
      (actionStd_.array() <= 0).any())
    throw Error(name() + ": model action_mean / action_std must be one row of " + std::to_string(actionDim_) +
                " values (std positive)");
  config_.bounds = loadBounds(state, name());
  config_.bounds.requireDims(actionDim_, name());
  report_ = ContextCorimpReport{};
  forEachSavedSetting(*this, [&](const char* key, auto& field) { loadSetting(state, key, field, name()); });
  const auto uncertainty = state.attributes.find("uncertainty");
  config_.uncertainty = Uncertainty::None;
  int members = 1;
  if (state.attributes.count("members")) loadSetting(state, "members", members, name());
  if (members < 1 || members > kMaxMembers)
    throw Error(name() + ": model has " + std::to_string(members) + " mean networks, expected 1 to " +
                std::to_string(kMaxMembers));
  if (uncertainty != state.attributes.end()) {
    try {
      config_.uncertainty = parseUncertainty(uncertainty->second);
    } catch (const Error& e) {
      throw Error(name() + ": model attribute " + e.what());
    }
    loadSetting(state, "std_scale", report_.std_scale, name());
    loadSetting(state, "test_within_1std", report_.test_within_1std, name());
    loadSetting(state, "test_within_2std", report_.test_within_2std, name());
    loadSetting(state, "variance_epochs", report_.variance_epochs, name());
    loadSetting(state, "variance_validation_nll", report_.variance_validation_nll, name());
    if (config_.uncertainty == Uncertainty::Ensemble && members < 2)
      throw Error(name() + ": model has " + std::to_string(members) + " member for uncertainty 'ensemble'");
    if (!std::isfinite(report_.std_scale) || report_.std_scale <= 0.0)
      throw Error(name() + ": model std_scale is not a positive number");
  }
  if (config_.uncertainty == Uncertainty::Ensemble)
    config_.ensemble_members = members;
  else
    config_.mean_networks = members;
  config_.partial_rows = state.attributes.count("partial_rows") > 0;
  std::vector<nn::Mlp> networks;
  for (int m = 0; m < members; ++m) {
    networks.push_back(buildNetwork(0));
    networks.back().loadParameters(state, memberPrefix(static_cast<std::size_t>(m)));
  }
  std::optional<nn::Mlp> variance;
  if (config_.uncertainty == Uncertainty::Gaussian) {
    variance.emplace(buildVarianceNetwork(0));
    variance->loadParameters(state, "variance/");
  }
  networks_ = std::move(networks);
  variance_ = std::move(variance);
}

}  // namespace corimp
