// corimp_ctx's fit, the uncertainty half: a variance network g(x) = log sigma^2 of the mean's errors (Gaussian),
// or the members' spread (ensemble); then one scale c on sigma, fitted to a Gaussian's coverage on the
// validation rows, and the test rows' RMSE and coverage.
#include <algorithm>
#include <cmath>
#include <limits>

#include "context_corimp_fit.h"
#include "corimp/nn/loss.h"

namespace corimp {

namespace {
/// folds of the cross-fitted variance targets under several mean networks: two networks on half the rows each
/// cost about as much as one more mean network
constexpr int kVarianceFolds = 2;

int foldOf(Eigen::Index position) { return static_cast<int>(position % kVarianceFolds); }
}  // namespace

// The least-squares fit over a log grid c in [0.05, 20] of
//   (P(|r| / sigma <= c) - 0.6827)^2 + (P(|r| / sigma <= 2c) - 0.9545)^2.
// A learned imputer's errors are heavier-tailed than a Gaussian: the maximum-likelihood scale (unit variance)
// then puts 80%+ of them within 1 sigma, so coverage is what the scale is fitted to.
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

// Under several mean networks the variance network learns cross-fitted errors: the mean of several networks
// fits its own training rows far closer than new ones, and a variance network learning those residuals learns
// errors too small and too even (walker2d-medium: 73% / 88% within 1 / 2 sigma). So kVarianceFolds more mean
// networks: fold k trains on the training rows at positions p with p mod K != k, and each row's error is the one
// of the network that never saw it. They fill nothing (they are dropped after the variance network's fit).
std::vector<nn::Mlp> ContextCorimpFit::fitFoldNetworks(std::size_t meanNetworks) {
  std::vector<nn::Mlp> folds;
  const bool crossFitted = config_.uncertainty == Uncertainty::Gaussian && meanNetworks > 1;
  for (int fold = 0; crossFitted && fold < kVarianceFolds && !self_.report_.stop_requested; ++fold) {
    std::vector<Index> rows;
    for (std::size_t r = 0; r < split_.train.size(); ++r)
      if (foldOf(static_cast<Index>(r)) != fold) rows.push_back(split_.train[r]);
    addFit(fitMeanNetwork(rows));
    folds.push_back(std::move(self_.networks_.front()));
  }
  return folds;
}

// r = y - f(x) for rows [0, rows) of a batch: f the mean of the mean networks, or, with `folds`, for each row
// the fold network that never saw it (`rowFolds`: each row's fold).
Eigen::Ref<const MatrixF> ContextCorimpFit::residuals(const Eigen::Ref<const MatrixF>& input,
                                                      const Eigen::Ref<const MatrixF>& target, Index rows,
                                                      std::vector<nn::Mlp>* folds, const std::vector<int>* rowFolds) {
  if (!folds) {
    self_.predict(input, fixedMean_.topRows(rows), nullptr);
    residual_.topRows(rows) = target - fixedMean_.topRows(rows);
    return residual_.topRows(rows);
  }
  for (int k = 0; k < kVarianceFolds; ++k) {
    const auto out = (*folds)[static_cast<std::size_t>(k)].forward(input, nn::Mode::Eval);
    for (Index r = 0; r < rows; ++r)
      if ((*rowFolds)[static_cast<std::size_t>(r)] == k) residual_.row(r) = target.row(r) - out.row(r);
  }
  return residual_.topRows(rows);
}

// Gaussian: g(x) = log sigma^2 minimises the masked NLL 0.5 (s + r^2 e^-s) of the fixed mean's residuals
// r = y - f(x) on fresh masks (cross-fitted: r from the fold network that left the row out); early stopping
// watches the NLL of the mean's residuals on the validation rows.
void ContextCorimpFit::fitVarianceNetwork(std::vector<nn::Mlp>& folds) {
  if (config_.uncertainty != Uncertainty::Gaussian || self_.report_.stop_requested) return;
  nn::Mlp& net = self_.variance_.emplace(self_.buildVarianceNetwork(rng_()));
  nn::Mlp scratch = self_.buildVarianceNetwork(0);
  residual_.resize(batchRows_, self_.actionDim_);
  fixedMean_.resize(batchRows_, self_.actionDim_);
  std::vector<int> rowFolds(static_cast<std::size_t>(batchRows_), 0);
  ContextBatch& batch = *batch_;
  EarlyStoppingTask task;
  task.train_rows = static_cast<Index>(split_.train.size());
  task.train_batch = [&](const Index* order, Index rows) {
    for (Index r = 0; r < rows; ++r) {
      encodeTrainingRow(split_.train[order[r]], batch, r, false);
      rowFolds[static_cast<std::size_t>(r)] = foldOf(order[r]);
    }
    const auto input = batch.input.topRows(rows);
    const auto r = residuals(input, batch.target.topRows(rows), rows, folds.empty() ? nullptr : &folds, &rowFolds);
    const auto logVariance = net.forward(input, nn::Mode::Train);
    Eigen::Ref<MatrixF> gradient = net.outputGradient();
    return nn::maskedGaussianNll(logVariance, r, batch.loss.topRows(rows), &gradient);
  };
  task.validation_loss = [&] {
    const ContextBatch& validation = *validation_;
    double loss = 0;
    for (Index start = 0; start < validation.input.rows(); start += batchRows_) {
      const Index rows = std::min(batchRows_, validation.input.rows() - start);
      const auto input = validation.input.middleRows(start, rows);
      const auto r = residuals(input, validation.target.middleRows(start, rows), rows, nullptr, nullptr);
      loss += rows * nn::maskedGaussianNll(net.forward(input, nn::Mode::Eval), r,
                                           validation.loss.middleRows(start, rows), nullptr);
    }
    return loss / static_cast<double>(validation.input.rows());
  };
  const FitReport fit =
      trainWithEarlyStopping(self_.name() + " variance", config_.training, task, net, scratch, rng_, progress_);
  self_.report_.variance_epochs = fit.epochs;
  self_.report_.variance_validation_nll = fit.best_validation_loss;
  self_.report_.train_seconds += fit.train_seconds;
  self_.report_.stop_requested = fit.stop_requested;
}

// visit(residual, sigma, dim) for every entry of `b` its loss mask covers, both standardised (sigma 0 without
// uncertainty).
template <class Visit>
void ContextCorimpFit::visitHidden(const ContextBatch& b, Visit&& visit) {
  const bool uncertain = config_.uncertainty != Uncertainty::None;
  for (Index start = 0; start < b.input.rows(); start += batchRows_) {
    const Index rows = std::min(batchRows_, b.input.rows() - start);
    Eigen::Ref<MatrixF> sigmaRows = sigma_.topRows(rows);
    self_.predict(b.input.middleRows(start, rows), mean_.topRows(rows), uncertain ? &sigmaRows : nullptr);
    for (Index r = 0; r < rows; ++r)
      for (Index j = 0; j < self_.actionDim_; ++j)
        if (b.loss(start + r, j)) visit(mean_(r, j) - b.target(start + r, j), uncertain ? sigma_(r, j) : 0.0f, j);
  }
}

// sigma <- c sigma, c from the validation rows' |r| / sigma (coverageMatchingScale).
void ContextCorimpFit::calibrate() {
  if (config_.uncertainty == Uncertainty::None) return;
  std::vector<double> standardised;
  visitHidden(*validation_, [&](double residual, double s, Index) {
    standardised.push_back(std::abs(residual) / std::max(s, 1e-12));
  });
  self_.report_.std_scale = coverageMatchingScale(std::move(standardised));
}

// On the test rows: RMSE = sqrt(mean (r sigma_j)^2) in action units, and the shares within 1 and 2 sigma.
void ContextCorimpFit::scoreTest() {
  double squared = 0;
  long hidden = 0, within1 = 0, within2 = 0;
  visitHidden(*test_, [&](double residual, double s, Index j) {
    squared += residual * residual * self_.actionStd_[j] * self_.actionStd_[j];
    ++hidden;
    within1 += std::abs(residual) <= s;
    within2 += std::abs(residual) <= 2 * s;
  });
  ContextCorimpReport& report = self_.report_;
  report.test_rmse = hidden > 0 ? std::sqrt(squared / hidden) : 0.0;
  if (config_.uncertainty != Uncertainty::None && hidden > 0) {
    report.test_within_1std = static_cast<double>(within1) / hidden;
    report.test_within_2std = static_cast<double>(within2) / hidden;
  }
}

}  // namespace corimp
