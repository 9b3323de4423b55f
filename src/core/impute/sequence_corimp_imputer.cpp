#include "corimp/impute/sequence_corimp_imputer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <tuple>

#include <Eigen/Cholesky>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/impute/complete_row_split.h"
#include "corimp/impute/mask_checks.h"
#include "corimp/impute/time_neighbours.h"
#include "corimp/nn/loss.h"
#include "masked_targets.h"
#include "mean_and_std.h"
#include "saved_settings.h"

namespace corimp {
namespace {

using Index = Eigen::Index;

/// j's observed neighbours of row `i` in [begin, end) by `observed(r)`, outside the gap [gapBegin, gapEnd)
/// that contains i, as `view` may read them (-1: none).
template <class Observed>
std::pair<Index, Index> neighboursAround(Index begin, Index end, Index i, Index gapBegin, Index gapEnd, TimeView view,
                                         Observed&& observed) {
  Index previous = gapBegin - 1;
  while (previous >= begin && !observed(previous)) --previous;
  Index next = gapEnd;
  while (next < end && !observed(next)) ++next;
  if (previous < begin) previous = -1;
  if (next >= end) next = -1;
  // Past: hold-last's neighbours (the next value only for a gap at the episode's start, which a live window,
  // ending at the row, never has); NextStep: the next step too, if it is observed.
  if (previous >= 0 && (view == TimeView::Past || (view == TimeView::NextStep && next != i + 1))) next = -1;
  return {previous, next};
}

/// Linear interpolation of column `c` of `values` at row `i` between rows p and n (-1: hold the other).
float between(const Eigen::Ref<const MatrixF>& values, Index c, Index i, Index p, Index n) {
  if (p < 0) return values(n, c);
  if (n < 0) return values(p, c);
  const double w = static_cast<double>(i - p) / static_cast<double>(n - p);
  return static_cast<float>((1.0 - w) * values(p, c) + w * values(n, c));
}

/// \brief The lengths of the data's runs of missing entries per dim (within episodes), to draw training
/// gaps from: the model learns the gaps this data has. A dim that never drops draws from every dim's runs.
class GapLengths {
 public:
  GapLengths(const ActionMask& mask, const std::vector<std::pair<Index, Index>>& episodes) : runs_(mask.cols()) {
    for (Index j = 0; j < mask.cols(); ++j)
      for (const auto& [begin, end] : episodes) {
        Index run = 0;
        for (Index i = begin; i <= end; ++i) {
          if (i < end && !mask(i, j)) {
            ++run;
          } else if (run > 0) {
            runs_[j].push_back(run);
            all_.push_back(run);
            run = 0;
          }
        }
      }
    if (all_.empty()) all_.push_back(1);
  }
  Index draw(Index dim, std::mt19937_64& rng) const {
    const std::vector<Index>& runs = runs_[dim].empty() ? all_ : runs_[dim];
    return runs[std::uniform_int_distribution<std::size_t>(0, runs.size() - 1)(rng)];
  }

 private:
  std::vector<std::vector<Index>> runs_;
  std::vector<Index> all_;
};

/// \brief The sums a ridge regression needs, added one sample at a time (no sample is kept).
struct RidgeSums {
  explicit RidgeSums(Index width)
      : xx(Eigen::MatrixXd::Zero(width, width)), x(Eigen::VectorXd::Zero(width)), xy(Eigen::VectorXd::Zero(width)) {}
  void add(const Eigen::Ref<const Eigen::VectorXd>& row, double target) {
    xx.selfadjointView<Eigen::Lower>().rankUpdate(row);
    x += row;
    xy += target * row;
    y += target;
    ++n;
  }
  /// Weights (on the raw columns) and intercept of the ridge regression with penalty `lambda` on standardised
  /// columns (the samples' mean squared error plus lambda times the squared weights); a constant column gets none.
  std::pair<Eigen::VectorXd, double> solve(double lambda) const {
    const double count = static_cast<double>(n);
    const Eigen::VectorXd mean = x / count;
    Eigen::MatrixXd covariance = xx.selfadjointView<Eigen::Lower>();
    covariance = covariance / count - mean * mean.transpose();
    Eigen::VectorXd scale = covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    for (Index c = 0; c < scale.size(); ++c) scale[c] = scale[c] > 1e-9 ? 1.0 / scale[c] : 0.0;
    const double yMean = y / count;
    Eigen::MatrixXd gram = scale.asDiagonal() * covariance * scale.asDiagonal();
    gram.diagonal().array() += lambda;
    const Eigen::VectorXd w = gram.ldlt().solve(scale.asDiagonal() * (xy / count - mean * yMean));
    const Eigen::VectorXd raw = scale.cwiseProduct(w);
    return {raw, yMean - mean.dot(raw)};
  }
  Eigen::MatrixXd xx;  ///< lower triangle of the sum of x x^T
  Eigen::VectorXd x, xy;
  double y = 0;
  Index n = 0;
};

}  // namespace

const std::vector<std::string>& sequenceModelNames() {
  static const std::vector<std::string> names = {"mlp", "ridge"};
  return names;
}

SequenceModel parseSequenceModel(const std::string& name) {
  return enumNamed<SequenceModel>(name, sequenceModelNames(), "sequence model");
}

const std::vector<std::string>& timeViewNames() {
  static const std::vector<std::string> names = {"both", "past", "next_step"};
  return names;
}

TimeView parseTimeView(const std::string& name) { return enumNamed<TimeView>(name, timeViewNames(), "time view"); }

SequenceCorimpImputer::SequenceCorimpImputer(const SequenceCorimpConfig& config) : config_(config) {}

Index SequenceCorimpImputer::inputWidth() const {
  // one-hot dim, 3 per action dim, the context's deviation, gap, neighbour values
  return 4 * actionDim_ + contextDim_ + 6;
}

nn::Mlp SequenceCorimpImputer::buildNetwork(std::uint64_t seed) const {
  nn::Mlp net(inputWidth(), seed);
  net.linear(config_.hidden).relu();
  net.linear(config_.hidden).relu();
  net.linear(1);  // the deviation from the base, in one-step changes of the dim
  return net;
}

void SequenceCorimpImputer::requireFitted() const {
  if (!fitted()) throw Error(name() + ": the imputer is not fitted (call fit or load first)");
}

float SequenceCorimpImputer::encode(const Eigen::Ref<const MatrixF>& actions, const Eigen::Ref<const ActionMask>& mask,
                                    const Eigen::Ref<const MatrixF>& context, const std::uint8_t* rowMask,
                                    const EntryPlace& at, float* input) const {
  const Index A = actionDim_, C = contextDim_, i = at.row, j = at.dim, p = at.previous, n = at.next;
  const bool anchored = p >= 0 || n >= 0;
  const float base = anchored ? between(actions, j, i, p, n) : actionMean_[j];
  float* x = input;
  for (Index k = 0; k < A; ++k) x[k] = k == j ? 1.0f : 0.0f;
  x += A;
  for (Index k = 0; k < A; ++k, x += 3) {
    const bool observed = rowMask[k] != 0;
    // k's own line over j's gap: where k was observed at j's neighbours too
    const bool line = observed && anchored && (p < 0 || mask(p, k)) && (n < 0 || mask(n, k));
    x[0] = observed ? 1.0f : 0.0f;
    x[1] = line ? 1.0f : 0.0f;
    x[2] = line ? (actions(i, k) - between(actions, k, i, p, n)) / stepStd_[k] : 0.0f;
  }
  for (Index c = 0; c < C; ++c)
    x[c] = anchored ? (context(i, c) - between(context, c, i, p, n)) / contextStepStd_[c] : 0.0f;
  x += C;
  x[0] = p >= 0 ? 1.0f : 0.0f;
  x[1] = n >= 0 ? 1.0f : 0.0f;
  x[2] = p >= 0 ? std::log1p(static_cast<float>(i - p)) : 0.0f;
  x[3] = n >= 0 ? std::log1p(static_cast<float>(n - i)) : 0.0f;
  x[4] = p >= 0 ? (actions(p, j) - actionMean_[j]) / actionStd_[j] : 0.0f;
  x[5] = n >= 0 ? (actions(n, j) - actionMean_[j]) / actionStd_[j] : 0.0f;
  return base;
}

void SequenceCorimpImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                  const FitProgress& progress) {
  learnEpisodes(actions, mask, context, Episodes{}, progress);
}

void SequenceCorimpImputer::learnEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                          const Episodes& episodes, const FitProgress& progress) {
  requireMaskShape(name(), actions, mask);
  if (context.cols() > 0 && context.rows() != actions.rows())
    throw Error(name() + ": context has " + std::to_string(context.rows()) + " rows, actions have " +
                std::to_string(actions.rows()));
  if (!context.allFinite()) throw Error(name() + ": context holds NaN or inf");
  actionDim_ = actions.cols();
  contextDim_ = context.cols();
  config_.bounds.requireDims(actionDim_, name());
  requireObservedWithin(config_.bounds, actions, mask, name());
  const MaskSampler sampler(mask);
  if (sampler.empty()) throw Error(name() + ": no action entry is missing, so there is nothing to learn");
  const auto ranges = episodes.ranges(actions.rows());
  std::vector<Index> episodeOf(static_cast<std::size_t>(actions.rows()));
  for (std::size_t e = 0; e < ranges.size(); ++e)
    for (Index i = ranges[e].first; i < ranges[e].second; ++i) episodeOf[static_cast<std::size_t>(i)] = e;
  std::mt19937_64 rng(config_.seed);
  const CompleteRowSplit split = splitObservedRows(name(), mask, rng);

  // Scales: values over the training rows' observed entries, one-step changes within episodes.
  actionMean_.resize(actionDim_), actionStd_.resize(actionDim_), stepStd_.resize(actionDim_);
  contextStepStd_.resize(contextDim_);
  const auto steps = [&](auto&& each) {
    for (const auto& [begin, end] : ranges)
      for (Index i = begin + 1; i < end; ++i) each(i);
  };
  for (Index j = 0; j < actionDim_; ++j) {
    std::tie(actionMean_[j], actionStd_[j]) = meanAndStd([&](auto&& add) {
      for (Index i : split.train)
        if (mask(i, j)) add(actions(i, j));
    });
    stepStd_[j] = meanAndStd([&](auto&& add) {
                    steps([&](Index i) {
                      if (mask(i, j) && mask(i - 1, j)) add(actions(i, j) - actions(i - 1, j));
                    });
                  }).second;
  }
  for (Index c = 0; c < contextDim_; ++c) {
    contextStepStd_[c] =
        meanAndStd([&](auto&& add) { steps([&](Index i) { add(context(i, c) - context(i - 1, c)); }); }).second;
  }

  // Targets: every observed entry of a split's rows.
  const auto entriesOf = [&](const std::vector<Index>& rows) {
    std::vector<std::pair<Index, Index>> entries;
    for (Index i : rows)
      for (Index j = 0; j < actionDim_; ++j)
        if (mask(i, j)) entries.emplace_back(i, j);
    return entries;
  };
  const auto train = entriesOf(split.train), validation = entriesOf(split.validation), test = entriesOf(split.test);
  const GapLengths gaps(mask, ranges);
  const Index width = inputWidth();
  std::vector<std::uint8_t> rowMask(static_cast<std::size_t>(actionDim_));
  // Entry (i, j) as a missing entry would be: j hidden over a gap drawn from the data's runs around it, the
  // row's other dims hidden like one of the data's missing sets. Returns its base; the target goes to `target`.
  const auto encodeTarget = [&](std::pair<Index, Index> entry, std::mt19937_64& draws, float* input, float& target) {
    const auto [i, j] = entry;
    const auto [begin, end] = ranges[static_cast<std::size_t>(episodeOf[static_cast<std::size_t>(i)])];
    const Index length = gaps.draw(j, draws);
    const Index gapBegin = i - std::uniform_int_distribution<Index>(0, length - 1)(draws);
    const auto [previous, next] = neighboursAround(begin, end, i, gapBegin, gapBegin + length, config_.view,
                                                   [&](Index r) { return mask(r, j) != 0; });
    const std::uint8_t* pattern = sampler.draw(draws);
    for (Index k = 0; k < actionDim_; ++k) rowMask[k] = mask(i, k) && pattern[k];
    rowMask[static_cast<std::size_t>(j)] = 0;
    const EntryPlace at{begin, end, i, j, previous, next};
    const float base = encode(actions, mask, context, rowMask.data(), at, input);
    target = (actions(i, j) - base) / stepStd_[j];
    return base;
  };
  // Validation and test entries get one fixed draw, so their losses compare across epochs.
  const auto fixedDraw = [&](const std::vector<std::pair<Index, Index>>& entries, std::uint64_t seed) {
    std::mt19937_64 draws(seed);
    const Index n = static_cast<Index>(entries.size());
    DrawnEntries f{entries, MatrixF(n, width), MatrixF(n, 1), {}};
    for (Index e = 0; e < n; ++e)
      f.base.push_back(
          encodeTarget(entries[static_cast<std::size_t>(e)], draws, f.input.row(e).data(), f.target(e, 0)));
    return f;
  };
  const DrawnEntries validationSet = fixedDraw(validation, rng()), testSet = fixedDraw(test, rng());
  if (train.empty() || validation.empty()) throw Error(name() + ": too few observed rows to fit on");
  network_.reset();
  ridgeWeights_.resize(0, 0);
  if (config_.model == SequenceModel::Ridge) {
    fitRidge(train, validationSet, encodeTarget, rng);
  } else {
    fitMlp(train, validationSet, encodeTarget, rng, progress);
  }
  report_.validation_rows = static_cast<Index>(split.validation.size());
  report_.test_rows = static_cast<Index>(split.test.size());
  const MatrixF testOutput = outputs(testSet.input, test);
  double squared = 0;
  for (std::size_t e = 0; e < test.size(); ++e) {
    const EntryPlace at{0, 0, test[e].first, test[e].second, -1, -1};
    const double error =
        toAction(at, testSet.base[e], testOutput(static_cast<Index>(e), 0)) - actions(test[e].first, test[e].second);
    squared += error * error;
  }
  report_.test_rmse = test.empty() ? 0.0 : std::sqrt(squared / static_cast<double>(test.size()));
}

MatrixF SequenceCorimpImputer::outputs(const MatrixF& input,
                                       const std::vector<std::pair<Index, Index>>& entries) const {
  MatrixF out(input.rows(), 1);
  if (config_.model == SequenceModel::Ridge) {
    for (Index e = 0; e < input.rows(); ++e)
      out(e, 0) = ridgeOutput(entries[static_cast<std::size_t>(e)].second, input.row(e).data());
    return out;
  }
  const Index batchRows = std::max(1, config_.training.batch);
  for (Index start = 0; start < input.rows(); start += batchRows) {
    const Index rows = std::min(batchRows, input.rows() - start);
    out.middleRows(start, rows) = network_->forward(input.middleRows(start, rows), nn::Mode::Eval);
  }
  return out;
}

void SequenceCorimpImputer::fitMlp(const std::vector<std::pair<Index, Index>>& train, const DrawnEntries& validation,
                                   const DrawEntry& draw, std::mt19937_64& rng, const FitProgress& progress) {
  nn::Mlp& net = network_.emplace(buildNetwork(rng()));
  nn::Mlp scratch = buildNetwork(0);
  const float delta = config_.training.huber_delta;
  const Index batchRows = std::max(1, config_.training.batch);
  MatrixF batchInput(batchRows, inputWidth()), batchTarget(batchRows, 1);
  EarlyStoppingTask task;
  task.train_rows = static_cast<Index>(train.size());
  task.train_batch = [&](const Index* order, Index rows) {
    for (Index r = 0; r < rows; ++r)
      draw(train[static_cast<std::size_t>(order[r])], rng, batchInput.row(r).data(), batchTarget(r, 0));
    const auto prediction = net.forward(batchInput.topRows(rows), nn::Mode::Train);
    return static_cast<double>(nn::huberLoss(prediction, batchTarget.topRows(rows), delta, net.outputGradient()));
  };
  task.validation_loss = [&] {
    return static_cast<double>(nn::huberLoss(outputs(validation.input, validation.entries), validation.target, delta));
  };
  report_ = trainWithEarlyStopping(name(), config_.training, task, net, scratch, rng, progress);
}

void SequenceCorimpImputer::fitRidge(const std::vector<std::pair<Index, Index>>& train, const DrawnEntries& validation,
                                     const DrawEntry& draw, std::mt19937_64& rng) {
  // Every training entry kRidgeDraws times, each with a gap of its own: the map sees the gap lengths the data has.
  constexpr int kRidgeDraws = 8;
  const Index width = inputWidth();
  std::vector<std::vector<Index>> ofDim(static_cast<std::size_t>(actionDim_));
  for (std::size_t e = 0; e < train.size(); ++e) ofDim[static_cast<std::size_t>(train[e].second)].push_back(e);
  ridgeWeights_ = MatrixF::Zero(actionDim_, width);
  ridgeBias_ = RowVectorF::Zero(actionDim_);
  std::vector<float> input(static_cast<std::size_t>(width));
  report_ = FitReport{};
  report_.closed_form = true;
  report_.train_rows = static_cast<Index>(train.size());
  for (Index j = 0; j < actionDim_; ++j) {
    const auto& entries = ofDim[static_cast<std::size_t>(j)];
    if (entries.empty()) continue;  // a dim never observed keeps its base
    RidgeSums sums(width);
    for (int pass = 0; pass < kRidgeDraws; ++pass)
      for (const Index e : entries) {
        float target = 0;
        draw(train[static_cast<std::size_t>(e)], rng, input.data(), target);
        sums.add(Eigen::Map<const RowVectorF>(input.data(), width).cast<double>().transpose(), target);
      }
    // The penalty of the lowest squared error on this dim's validation entries; with none, the middle one.
    std::vector<Index> checks;
    for (std::size_t e = 0; e < validation.entries.size(); ++e)
      if (validation.entries[e].second == j) checks.push_back(static_cast<Index>(e));
    std::pair<Eigen::VectorXd, double> chosen;
    if (checks.empty()) {
      chosen = sums.solve(1e-2);
    } else {
      double best = std::numeric_limits<double>::infinity();
      for (const double lambda : {1e-4, 1e-3, 1e-2, 1e-1, 1.0}) {
        auto fit = sums.solve(lambda);
        double squared = 0;
        for (const Index r : checks) {
          const double error =
              validation.input.row(r).cast<double>().dot(fit.first) + fit.second - validation.target(r, 0);
          squared += error * error;
        }
        if (squared < best) best = squared, chosen = std::move(fit);
      }
    }
    ridgeWeights_.row(j) = chosen.first.cast<float>().transpose();
    ridgeBias_[j] = static_cast<float>(chosen.second);
  }
  const MatrixF out = outputs(validation.input, validation.entries);  // validation is never empty (learnEpisodes)
  report_.best_validation_loss =
      static_cast<double>((out - validation.target).squaredNorm()) / static_cast<double>(out.rows());
}

MatrixF SequenceCorimpImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const {
  return imputeEpisodes(actions, mask, context, Episodes{});
}

MatrixF SequenceCorimpImputer::imputeEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                              const Episodes& episodes) const {
  requireFitted();
  requireMaskShape(name(), actions, mask);
  requireActionDim(name(), actions, actionDim_);
  if (context.cols() != contextDim_ || (contextDim_ > 0 && context.rows() != actions.rows()))
    throw Error(name() + ": context is " + std::to_string(context.rows()) + " x " + std::to_string(context.cols()) +
                ", the model was fitted with " + std::to_string(contextDim_) + " context columns per action row");
  MatrixF out = actions;
  const Index batchRows = std::max(1, config_.training.batch);
  MatrixF input(batchRows, inputWidth());
  std::vector<EntryPlace> places;
  std::vector<float> bases;
  const auto flush = [&] {
    const Index count = static_cast<Index>(places.size());
    if (config_.model == SequenceModel::Ridge) {
      for (Index e = 0; e < count; ++e)
        out(places[e].row, places[e].dim) =
            toAction(places[e], bases[e], ridgeOutput(places[e].dim, input.row(e).data()));
    } else {
      const auto output = network_->forward(input.topRows(count), nn::Mode::Eval);
      for (Index e = 0; e < count; ++e) out(places[e].row, places[e].dim) = toAction(places[e], bases[e], output(e, 0));
    }
    places.clear();
    bases.clear();
  };
  for (const auto& [begin, end] : episodes.ranges(actions.rows()))
    for (Index j = 0; j < actionDim_; ++j)
      for (Index i = begin; i < end; ++i) {
        if (mask(i, j)) continue;
        Index gapEnd = i;
        while (gapEnd < end && !mask(gapEnd, j)) ++gapEnd;
        const auto [previous, next] =
            neighboursAround(begin, end, i, i, gapEnd, config_.view, [&](Index r) { return mask(r, j) != 0; });
        places.push_back({begin, end, i, j, previous, next});
        bases.push_back(encode(actions, mask, context, mask.row(i).data(), places.back(),
                               input.row(static_cast<Index>(places.size() - 1)).data()));
        if (static_cast<Index>(places.size()) == batchRows) flush();
      }
  if (!places.empty()) flush();
  return out;
}

void SequenceCorimpImputer::imputeInWindow(Eigen::Ref<MatrixF> actions, const Eigen::Ref<const ActionMask>& mask,
                                           const Eigen::Ref<const MatrixF>& context, Index row) const {
  requireFitted();
  if (actions.cols() != actionDim_ || mask.cols() != actionDim_ || context.cols() != contextDim_ ||
      mask.rows() != actions.rows() || context.rows() != actions.rows() || row < 0 || row >= actions.rows())
    throw Error(name() + ": a window of " + std::to_string(actions.cols()) + " actions and " +
                std::to_string(context.cols()) + " context values per row, the model takes " +
                std::to_string(actionDim_) + " and " + std::to_string(contextDim_));
  if (config_.view == TimeView::Both)
    throw Error(name() + ": a model fitted with time view 'both' needs the future; fit with --time-view past");
  rowInput_.resize(actionDim_, inputWidth());  // no-op after the first call
  rowInput_.setZero();
  EntryPlace places[64];
  float bases[64];
  Index count = 0;
  for (Index j = 0; j < actionDim_ && j < 64; ++j) {
    if (mask(row, j)) continue;
    const auto [previous, next] =
        neighboursAround(0, actions.rows(), row, row, row + 1, config_.view, [&](Index r) { return mask(r, j) != 0; });
    places[count] = {0, actions.rows(), row, j, previous, next};
    bases[count] = encode(actions, mask, context, mask.row(row).data(), places[count], rowInput_.row(count).data());
    ++count;
  }
  if (count == 0) return;
  if (config_.model == SequenceModel::Ridge) {
    for (Index e = 0; e < count; ++e)
      actions(row, places[e].dim) = toAction(places[e], bases[e], ridgeOutput(places[e].dim, rowInput_.row(e).data()));
    return;
  }
  const auto output = network_->forward(rowInput_, nn::Mode::Eval);
  for (Index e = 0; e < count; ++e) actions(row, places[e].dim) = toAction(places[e], bases[e], output(e, 0));
}

ModelState SequenceCorimpImputer::save() const {
  requireFitted();
  ModelState state;
  state.attributes["method"] = name();
  state.attributes["sequence_model"] = sequenceModelNames()[static_cast<std::size_t>(config_.model)];
  if (config_.model == SequenceModel::Ridge) {
    state.arrays["ridge_weights"] = ridgeWeights_;
    state.arrays["ridge_bias"] = MatrixF(ridgeBias_);
  } else {
    network_->saveParameters(state);
    state.attributes["architecture"] = network_->describe();
  }
  state.attributes["time_view"] = timeViewNames()[static_cast<std::size_t>(config_.view)];
  state.setNumber("action_dim", static_cast<double>(actionDim_));
  state.setNumber("context_dim", static_cast<double>(contextDim_));
  for (const auto& [key, values] : {std::pair<const char*, const RowVectorF*>{"action_mean", &actionMean_},
                                    {"action_std", &actionStd_},
                                    {"step_std", &stepStd_},
                                    {"context_step_std", &contextStepStd_}})
    state.arrays[key] = MatrixF(*values);
  saveBounds(state, config_.bounds);
  saveSetting(state, "seed", config_.seed);
  saveSetting(state, "hidden", config_.hidden);
  saveSetting(state, "learning_rate", config_.training.learning_rate);
  saveSetting(state, "batch", config_.training.batch);
  saveSetting(state, "huber_delta", config_.training.huber_delta);
  saveSetting(state, "patience", config_.training.patience);
  saveSetting(state, "epochs_trained", report_.epochs);
  saveSetting(state, "best_epoch", report_.best_epoch);
  saveSetting(state, "best_validation_loss", report_.best_validation_loss);
  saveSetting(state, "test_rmse", report_.test_rmse);
  return state;
}

void SequenceCorimpImputer::load(const ModelState& state) {
  if (state.attribute("method") != name())
    throw Error(name() + ": model file holds method '" + state.attribute("method") + "'");
  const Index a = static_cast<Index>(state.number("action_dim")), c = static_cast<Index>(state.number("context_dim"));
  if (a < 1 || a > 64 || c < 0) throw Error(name() + ": model has bad action_dim / context_dim attributes");
  actionDim_ = a;
  contextDim_ = c;
  try {
    config_.view = parseTimeView(state.attribute("time_view"));
  } catch (const Error& e) {
    throw Error(name() + ": model attribute " + e.what());
  }
  const auto row = [&](const char* key, Index size, bool positive) {
    return loadRow(state, key, size, positive, name());
  };
  actionMean_ = row("action_mean", a, false);
  actionStd_ = row("action_std", a, true);
  stepStd_ = row("step_std", a, true);
  contextStepStd_ = row("context_step_std", c, true);
  config_.bounds = loadBounds(state, name());
  config_.bounds.requireDims(actionDim_, name());
  report_ = FitReport{};
  loadSetting(state, "seed", config_.seed, name());
  loadSetting(state, "hidden", config_.hidden, name());
  loadSetting(state, "learning_rate", config_.training.learning_rate, name());
  loadSetting(state, "batch", config_.training.batch, name());
  loadSetting(state, "huber_delta", config_.training.huber_delta, name());
  loadSetting(state, "patience", config_.training.patience, name());
  loadSetting(state, "epochs_trained", report_.epochs, name());
  loadSetting(state, "best_epoch", report_.best_epoch, name());
  loadSetting(state, "best_validation_loss", report_.best_validation_loss, name());
  loadSetting(state, "test_rmse", report_.test_rmse, name());
  try {  // a file from before the ridge map holds an MLP
    config_.model = parseSequenceModel(state.attributeOr("sequence_model", "mlp"));
  } catch (const Error& e) {
    throw Error(name() + ": model attribute " + e.what());
  }
  network_.reset();
  ridgeWeights_.resize(0, 0);
  report_.closed_form = config_.model == SequenceModel::Ridge;
  if (config_.model == SequenceModel::Ridge) {
    const MatrixF& weights = state.array("ridge_weights");
    if (weights.rows() != a || weights.cols() != inputWidth() || !weights.allFinite())
      throw Error(name() + ": model array 'ridge_weights' must be " + std::to_string(a) + " x " +
                  std::to_string(inputWidth()) + " finite values");
    ridgeBias_ = row("ridge_bias", a, false);
    ridgeWeights_ = weights;
    return;
  }
  if (config_.hidden < 1 || config_.hidden > 65536) throw Error(name() + ": model hidden width is out of range");
  nn::Mlp net = buildNetwork(0);
  net.loadParameters(state);
  network_.emplace(std::move(net));
}

}  // namespace corimp
