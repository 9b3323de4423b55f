#include "corimp/impute/mice_imputer.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "corimp/data/error.h"
#include "corimp/impute/bayesian_ridge.h"
#include "corimp/impute/mask_patterns.h"

namespace corimp {
namespace {

using Index = Eigen::Index;

/// The rows of one mask pattern (column-major, so one feature of the pattern is contiguous) with the
/// current imputations filled in.
struct PatternBlock {
  MaskPattern pattern;
  Eigen::MatrixXd values;
};

std::vector<PatternBlock> meanFilledBlocks(const MatrixF& actions, const ActionMask& mask, const VectorD& means,
                                           const std::string& source) {
  const Index p = actions.cols();
  std::vector<PatternBlock> blocks;
  for (MaskPattern& pattern : groupByMaskPattern(mask, source)) {
    PatternBlock block{std::move(pattern), Eigen::MatrixXd(0, p)};
    const Index n = static_cast<Index>(block.pattern.rows.size());
    block.values.resize(n, p);
    std::vector<bool> observed(static_cast<std::size_t>(p));
    for (Index c = 0; c < p; ++c) observed[c] = block.pattern.observes(c);
    for (Index i = 0; i < n; ++i) {  // one pass over the (row-major) input rows
      const float* row = &actions(block.pattern.rows[i], 0);
      for (Index c = 0; c < p; ++c) block.values(i, c) = observed[c] ? double{row[c]} : means[c];
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

/// Replaces the step's feature in every row of `block` by its prediction; adds |change| per row to
/// `row_change` (block rows long) when given. `prediction` is scratch space, reused between calls.
void predictFeature(const MiceImputer::Step& step, PatternBlock& block, double* row_change,
                    Eigen::VectorXd& prediction) {
  prediction.setConstant(block.values.rows(), step.intercept);
  Index k = 0;
  for (Index c = 0; c < block.values.cols(); ++c) {
    if (c != step.feature) prediction.noalias() += step.coef[k++] * block.values.col(c);
  }
  if (row_change != nullptr) {
    Eigen::Map<Eigen::VectorXd>(row_change, prediction.size()) +=
        (prediction - block.values.col(step.feature)).cwiseAbs();
  }
  block.values.col(step.feature) = prediction;
}

/// Per-pattern sums about a fixed shift (the column means, which keeps the sums well conditioned):
/// Gram matrix of (x - shift) and its column sums.
struct ShiftedMoments {
  Eigen::MatrixXd gram;
  Eigen::VectorXd sum;

  ShiftedMoments(const Eigen::MatrixXd& values, const VectorD& shift)
      : gram(shift.size(), shift.size()), sum(shift.size()) {
    for (Index c = 0; c < values.cols(); ++c) update(values, shift, c);
  }

  /// Refreshes the row and column of `feature` after its values changed.
  void update(const Eigen::MatrixXd& values, const VectorD& shift, Index feature) {
    const auto changed = values.col(feature).array() - shift[feature];
    for (Index c = 0; c < values.cols(); ++c) {
      gram(feature, c) = gram(c, feature) = (changed * (values.col(c).array() - shift[c])).sum();
    }
    sum[feature] = changed.sum();
  }
};

/// Moments for regressing `feature` on all other columns over the rows of `blocks` observing it.
LinearMoments regressionMoments(const std::vector<PatternBlock>& blocks, const std::vector<ShiftedMoments>& sums,
                                const VectorD& shift, Index feature) {
  const Index p = shift.size();
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(p);
  double count = 0.0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    if (!blocks[b].pattern.observes(feature)) continue;
    gram += sums[b].gram;
    sum += sums[b].sum;
    count += static_cast<double>(blocks[b].values.rows());
  }
  const Eigen::VectorXd mean_deviation = sum / count;
  const Eigen::MatrixXd centred = gram - count * mean_deviation * mean_deviation.transpose();
  const VectorD mean = mean_deviation + shift;

  std::vector<Index> others;
  for (Index c = 0; c < p; ++c) {
    if (c != feature) others.push_back(c);
  }
  LinearMoments moments;
  moments.count = count;
  moments.x_mean = mean(others);
  moments.y_mean = mean[feature];
  moments.xx = centred(others, others);
  moments.xy = centred(others, feature);
  moments.yy = centred(feature, feature);
  return moments;
}

MatrixF scatterImputed(const MatrixF& actions, const std::vector<PatternBlock>& blocks) {
  MatrixF imputed = actions;
  for (const PatternBlock& block : blocks) {
    for (Index c = 0; c < imputed.cols(); ++c) {
      if (block.pattern.observes(c)) continue;
      for (Index i = 0; i < block.values.rows(); ++i) {
        imputed(block.pattern.rows[i], c) = static_cast<float>(block.values(i, c));
      }
    }
  }
  return imputed;
}

// Model files hold float arrays; a double is kept as float hi + float lo (about 48 significant bits),
// so a reloaded model predicts the same float32 values.
void storeDoubles(ModelState& state, const std::string& name, const Eigen::MatrixXd& values) {
  const MatrixF hi = values.cast<float>();
  state.arrays[name + "_hi"] = hi;
  state.arrays[name + "_lo"] = (values - hi.cast<double>()).cast<float>();
}

Eigen::MatrixXd loadDoubles(const ModelState& state, const std::string& name, Index rows, Index cols) {
  const MatrixF& hi = state.array(name + "_hi");
  const MatrixF& lo = state.array(name + "_lo");
  if (hi.rows() != rows || hi.cols() != cols || lo.rows() != rows || lo.cols() != cols) {
    throw Error("mice model: array '" + name + "' should be " + std::to_string(rows) + "x" + std::to_string(cols));
  }
  return hi.cast<double>() + lo.cast<double>();
}

}  // namespace

MiceImputer::MiceImputer(int max_iter, double tol) : maxIter_(max_iter), tol_(tol) {
  if (max_iter < 0) throw Error("mice: max_iter must be >= 0, got " + std::to_string(max_iter));
  if (!(tol >= 0.0)) throw Error("mice: tol must be >= 0, got " + std::to_string(tol));
}

void MiceImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF&, const FitProgress&) {
  checkImputeInput(actions, mask, actions.cols(), "mice fit");
  const Index p = actions.cols();
  VectorD means = VectorD::Zero(p);
  Eigen::VectorXi observed_count = Eigen::VectorXi::Zero(p);
  double max_abs_observed = 0.0;
  for (Index r = 0; r < actions.rows(); ++r) {
    for (Index c = 0; c < p; ++c) {
      if (!mask(r, c)) continue;
      means[c] += actions(r, c);
      max_abs_observed = std::max(max_abs_observed, std::abs(double{actions(r, c)}));
      ++observed_count[c];
    }
  }
  for (Index c = 0; c < p; ++c) {
    if (observed_count[c] == 0) throw Error("mice fit: action column " + std::to_string(c) + " has no observed value");
    means[c] /= static_cast<double>(observed_count[c]);
  }
  means_ = means;
  sequence_.clear();
  rounds_ = 0;
  if (maxIter_ == 0 || p == 1) return;  // sklearn: initial imputation only

  std::vector<PatternBlock> blocks = meanFilledBlocks(actions, mask, means_, "mice fit");
  std::vector<ShiftedMoments> sums;
  for (const PatternBlock& block : blocks) sums.emplace_back(block.values, means_);

  // 'ascending': fewest missing first, ties by column index (numpy's stable mergesort).
  std::vector<Index> order(p);
  std::iota(order.begin(), order.end(), Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return observed_count[a] > observed_count[b]; });

  const double normalized_tol = tol_ * max_abs_observed;
  std::vector<Eigen::VectorXd> row_change(blocks.size());
  Eigen::VectorXd prediction;
  for (int round = 1; round <= maxIter_; ++round) {
    for (std::size_t b = 0; b < blocks.size(); ++b) row_change[b].setZero(blocks[b].values.rows());
    for (const Index feature : order) {
      BayesianRidge regression;
      regression.fit(regressionMoments(blocks, sums, means_, feature));
      const Step step{feature, regression.coef(), regression.intercept()};
      for (std::size_t b = 0; b < blocks.size(); ++b) {
        if (blocks[b].pattern.observes(feature)) continue;
        predictFeature(step, blocks[b], row_change[b].data(), prediction);
        sums[b].update(blocks[b].values, means_, feature);
      }
      sequence_.push_back(step);
    }
    rounds_ = round;
    // sklearn: np.linalg.norm(Xt - Xt_previous, ord=np.inf) on a matrix = largest row sum of |change|.
    double inf_norm = 0.0;
    for (const Eigen::VectorXd& change : row_change) {
      if (change.size() > 0) inf_norm = std::max(inf_norm, change.maxCoeff());
    }
    if (inf_norm < normalized_tol) break;
  }
}

MatrixF MiceImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& /*context*/) const {
  if (means_.size() == 0) throw Error("mice impute: the imputer is not fitted");
  checkImputeInput(actions, mask, means_.size(), "mice impute");
  std::vector<PatternBlock> blocks = meanFilledBlocks(actions, mask, means_, "mice impute");
  Eigen::VectorXd prediction;
  for (const Step& step : sequence_) {
    for (PatternBlock& block : blocks) {
      if (!block.pattern.observes(step.feature)) predictFeature(step, block, nullptr, prediction);
    }
  }
  return scatterImputed(actions, blocks);
}

void MiceImputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                            const Eigen::Ref<const RowVectorF>& /*context*/) const {
  if (means_.size() == 0) throw Error("mice impute: the imputer is not fitted");
  const Index p = means_.size();
  checkImputeRow(row, observed, p, "mice impute");
  rowValues_.resize(p);  // no-op after the first call
  bool complete = true;
  for (Index c = 0; c < p; ++c) {
    rowValues_[c] = observed[c] ? double{row[c]} : means_[c];
    complete = complete && observed[c];
  }
  if (complete) return;
  // predictFeature's arithmetic for a block of one row: intercept, then coefficient x value in
  // ascending column order.
  for (const Step& step : sequence_) {
    if (observed[step.feature]) continue;
    double prediction = step.intercept;
    Index k = 0;
    for (Index c = 0; c < p; ++c) {
      if (c != step.feature) prediction += step.coef[k++] * rowValues_[c];
    }
    rowValues_[step.feature] = prediction;
  }
  for (Index c = 0; c < p; ++c) {
    if (!observed[c]) row[c] = static_cast<float>(rowValues_[c]);
  }
}

ModelState MiceImputer::save() const {
  if (means_.size() == 0) throw Error("mice save: the imputer is not fitted");
  const Index p = means_.size();
  const Index steps = static_cast<Index>(sequence_.size());
  ModelState state;
  state.attributes["method"] = name();
  state.attributes["max_iter"] = std::to_string(maxIter_);
  state.attributes["rounds"] = std::to_string(rounds_);
  storeDoubles(state, "means", means_.transpose());
  MatrixF features(steps, 1);
  Eigen::MatrixXd coefficients(steps, p);  // p - 1 coefficients, then the intercept
  for (Index s = 0; s < steps; ++s) {
    features(s, 0) = static_cast<float>(sequence_[s].feature);
    coefficients.row(s).head(p - 1) = sequence_[s].coef.transpose();
    coefficients(s, p - 1) = sequence_[s].intercept;
  }
  state.arrays["step_feature"] = features;
  storeDoubles(state, "step_coefficients", coefficients);
  return state;
}

void MiceImputer::load(const ModelState& state) {
  if (state.attribute("method") != name()) {
    throw Error("mice model: method is '" + state.attribute("method") + "', expected 'mice'");
  }
  const Index p = state.array("means_hi").cols();
  if (p < 1) throw Error("mice model: array 'means_hi' is empty");
  const MatrixF& features = state.array("step_feature");
  const Index steps = features.rows();
  if (features.cols() != 1) throw Error("mice model: array 'step_feature' should have 1 column");
  const VectorD means = loadDoubles(state, "means", 1, p).transpose();
  const Eigen::MatrixXd coefficients = loadDoubles(state, "step_coefficients", steps, p);
  std::vector<Step> sequence;
  for (Index s = 0; s < steps; ++s) {
    const float feature = features(s, 0);
    if (!(feature >= 0.0f && feature < static_cast<float>(p)) || feature != std::floor(feature)) {
      throw Error("mice model: step_feature[" + std::to_string(s) + "] = " + std::to_string(feature) +
                  " is not a column index below " + std::to_string(p));
    }
    sequence.push_back(
        Step{static_cast<Index>(feature), coefficients.row(s).head(p - 1).transpose(), coefficients(s, p - 1)});
  }
  int max_iter = 0;
  int rounds = 0;
  try {
    max_iter = std::stoi(state.attribute("max_iter"));
    rounds = std::stoi(state.attribute("rounds"));
  } catch (const std::logic_error&) {
    throw Error("mice model: attributes 'max_iter' and 'rounds' must be integers");
  }
  maxIter_ = max_iter;
  rounds_ = rounds;
  means_ = means;
  sequence_ = std::move(sequence);
}

}  // namespace corimp
