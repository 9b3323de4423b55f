// corimp_ctx's fit, the mean half: the network f maps x = [a_std * m, m, (c - mu_c) / sigma_c] to the
// standardised actions, trained by the masked Huber loss on entries the training masks hid.
#include "context_corimp_fit.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "corimp/data/error.h"
#include "corimp/impute/mask_checks.h"
#include "corimp/nn/loss.h"
#include "mean_and_std.h"

namespace corimp {

ContextCorimpFit::ContextCorimpFit(ContextCorimpImputer& imputer, const MatrixF& actions, const ActionMask& mask,
                                   const MatrixF& context, const FitProgress& progress)
    : self_(imputer),
      config_(imputer.config_),
      actions_(actions),
      mask_(mask),
      context_(context),
      progress_(progress),
      rng_(imputer.config_.seed) {
  checkInputs();
  self_.actionDim_ = actions.cols();
  config_.bounds.requireDims(self_.actionDim_, self_.name());
  requireObservedWithin(config_.bounds, actions, mask, self_.name());
  sampler_.emplace(mask);
  if (sampler_->empty()) throw Error(self_.name() + ": no action entry is missing, so there is nothing to learn");
  split_ =
      config_.partial_rows ? splitObservedRows(self_.name(), mask, rng_) : splitCompleteRows(self_.name(), mask, rng_);
  masks_.emplace(*sampler_, config_.partial_rows, self_.actionDim_);
  inputMask_.resize(static_cast<std::size_t>(self_.actionDim_));
  self_.contextDim_ = context.cols();
}

void ContextCorimpFit::checkInputs() const {
  const std::string& name = self_.name();
  requireMaskShape(name, actions_, mask_);
  if (context_.cols() > 0 && context_.rows() != actions_.rows())
    throw Error(name + ": context has " + std::to_string(context_.rows()) + " rows, actions have " +
                std::to_string(actions_.rows()));
  if (!context_.allFinite()) throw Error(name + ": context holds NaN or inf");
  if (config_.uncertainty == Uncertainty::Ensemble && config_.ensemble_members < 2)
    throw Error(name + ": an ensemble needs at least 2 members, got " + std::to_string(config_.ensemble_members));
  if (config_.mean_networks < 1 || config_.mean_networks > kMaxContextMembers)
    throw Error(name + ": mean_networks must be 1 to " + std::to_string(kMaxContextMembers) + ", got " +
                std::to_string(config_.mean_networks));
  const Index contextDim = context_.cols();
  if (config_.transition_deltas && (contextDim == 0 || contextDim % 2 != 0))
    throw Error(name + ": transition deltas need a transition context (s, s'), an even number of columns; got " +
                std::to_string(contextDim));
}

void ContextCorimpFit::run() {
  standardiseContext();
  standardiseActions();
  // Validation and test rows get one fixed draw of masks, so their losses compare across epochs.
  validation_.emplace(fixedBatch(split_.validation));
  test_.emplace(fixedBatch(split_.test));
  batchRows_ = std::max(1, config_.training.batch);
  batch_.emplace(batchRows_, self_.inputWidth(), self_.actionDim_);
  mean_.resize(batchRows_, self_.actionDim_);
  sigma_.resize(batchRows_, self_.actionDim_);
  self_.report_ = ContextCorimpReport{};
  self_.variance_.reset();
  std::vector<nn::Mlp> means = fitMeanNetworks();
  std::vector<nn::Mlp> folds = fitFoldNetworks(means.size());
  self_.networks_ = std::move(means);
  fitVarianceNetwork(folds);
  finishReport();
  calibrate();
  scoreTest();
}

// Feature k over the training rows: mu_k = E[x_k], sigma_k = sqrt(E[x_k^2] - mu_k^2) + 1e-3 (positions and
// velocities differ in scale by 10x; the 1e-3 keeps a constant column finite).
void ContextCorimpFit::standardiseContext() {
  const Index k = self_.contextDim_ + (config_.transition_deltas ? self_.contextDim_ / 2 : 0);
  self_.contextMean_ = RowVectorF::Zero(k);
  self_.contextStd_ = RowVectorF::Ones(k);
  if (k == 0) return;
  Eigen::Matrix<double, 1, Eigen::Dynamic> sum = Eigen::Matrix<double, 1, Eigen::Dynamic>::Zero(k), squares = sum;
  for (Index i : split_.train)
    for (Index c = 0; c < k; ++c) {
      const double value = self_.feature(context_.row(i).data(), c);
      sum[c] += value;
      squares[c] += value * value;
    }
  const double n = static_cast<double>(split_.train.size());
  for (Index c = 0; c < k; ++c) {
    const double mean = sum[c] / n;
    self_.contextMean_[c] = static_cast<float>(mean);
    self_.contextStd_[c] = static_cast<float>(std::sqrt(std::max(squares[c] / n - mean * mean, 0.0)) + 1e-3);
  }
}

// Action dim j over the training rows' observed entries: a_std = (a - mu_j) / sigma_j (a robot's torques span
// tens of Nm; the network's inputs and targets are of unit scale whatever the units).
void ContextCorimpFit::standardiseActions() {
  const Index actionDim = self_.actionDim_;
  self_.actionMean_.resize(actionDim);
  self_.actionStd_.resize(actionDim);
  for (Index j = 0; j < actionDim; ++j)
    std::tie(self_.actionMean_[j], self_.actionStd_[j]) = meanAndStd([&](auto&& add) {
      for (Index i : split_.train)
        if (mask_(i, j)) add(actions_(i, j));
    });
}

// Row r of `b` from data row i with fresh masks; the target holds only the entries the loss covers, so a
// missing entry's stored value (whatever it is) is never read.
void ContextCorimpFit::encodeTrainingRow(Index i, ContextBatch& b, Index r, bool heldOut) {
  masks_->draw(mask_.row(i).data(), rng_, inputMask_.data(), b.loss.row(r).data(), heldOut);
  for (Index j = 0; j < self_.actionDim_; ++j)
    b.target(r, j) = b.loss(r, j) ? (actions_(i, j) - self_.actionMean_[j]) / self_.actionStd_[j] : 0.0f;
  self_.encodeRow(actions_.row(i).data(), inputMask_.data(), contextOf(i), b.input.row(r).data());
}

ContextBatch ContextCorimpFit::fixedBatch(const std::vector<Index>& rows) {
  ContextBatch b(static_cast<Index>(rows.size()), self_.inputWidth(), self_.actionDim_);
  for (std::size_t r = 0; r < rows.size(); ++r) encodeTrainingRow(rows[r], b, static_cast<Index>(r), true);
  return b;
}

// What early stopping watches: the masked Huber loss of the networks' mean on the validation rows,
// (1/N) sum_batches rows * L_Huber(f(x), y).
double ContextCorimpFit::validationLoss() {
  const ContextBatch& validation = *validation_;
  double loss = 0;
  for (Index start = 0; start < validation.input.rows(); start += batchRows_) {
    const Index rows = std::min(batchRows_, validation.input.rows() - start);
    self_.predict(validation.input.middleRows(start, rows), mean_.topRows(rows), nullptr);
    loss += rows * nn::maskedHuberLoss(mean_.topRows(rows), validation.target.middleRows(start, rows),
                                       validation.loss.middleRows(start, rows), config_.training.huber_delta, nullptr);
  }
  return loss / static_cast<double>(validation.input.rows());
}

// One mean network on `rows`, alone in networks_ (so early stopping watches its own loss): Adam on
// L_Huber(f(x), y) over batches with fresh masks.
FitReport ContextCorimpFit::fitMeanNetwork(const std::vector<Index>& rows) {
  self_.networks_.clear();
  nn::Mlp& net = self_.networks_.emplace_back(self_.buildNetwork(rng_()));
  nn::Mlp scratch = self_.buildNetwork(0);
  ContextBatch& batch = *batch_;
  EarlyStoppingTask task;
  task.train_rows = static_cast<Index>(rows.size());
  task.train_batch = [&](const Index* order, Index n) {
    for (Index r = 0; r < n; ++r) encodeTrainingRow(rows[order[r]], batch, r, false);
    const auto prediction = net.forward(batch.input.topRows(n), nn::Mode::Train);
    Eigen::Ref<MatrixF> gradient = net.outputGradient();
    return nn::maskedHuberLoss(prediction, batch.target.topRows(n), batch.loss.topRows(n), config_.training.huber_delta,
                               &gradient);
  };
  task.validation_loss = [this] { return validationLoss(); };
  return trainWithEarlyStopping(self_.name(), config_.training, task, net, scratch, rng_, progress_);
}

// A later network's epochs and time add to the report of the first.
void ContextCorimpFit::addFit(const FitReport& fit) {
  self_.report_.epochs += fit.epochs;
  self_.report_.train_seconds += fit.train_seconds;
  self_.report_.stop_requested = fit.stop_requested;  // the networks trained so far are the mean
}

// The members (an ensemble's, or mean_networks), one after another on every training row; the report's
// common part is the first network's fit.
std::vector<nn::Mlp> ContextCorimpFit::fitMeanNetworks() {
  std::vector<nn::Mlp> trained;
  for (int member = 0; member < self_.members() && !self_.report_.stop_requested; ++member) {
    const FitReport fit = fitMeanNetwork(split_.train);
    trained.push_back(std::move(self_.networks_.front()));
    if (member == 0)
      static_cast<FitReport&>(self_.report_) = fit;
    else
      addFit(fit);
  }
  return trained;
}

// Several networks: the validation loss and speed are those of their mean.
void ContextCorimpFit::finishReport() {
  ContextCorimpReport& report = self_.report_;
  if (self_.networks_.size() > 1) {
    report.best_validation_loss = validationLoss();
    report.rows_per_second = report.train_seconds > 0.0
                                 ? static_cast<double>(report.epochs) * split_.train.size() / report.train_seconds
                                 : 0.0;
  }
  report.validation_rows = static_cast<Index>(split_.validation.size());
  report.test_rows = static_cast<Index>(split_.test.size());
  report.mask_patterns = sampler_->size();
}

}  // namespace corimp
