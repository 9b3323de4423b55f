#include "corimp/impute/context_corimp_imputer.h"

#include <algorithm>
#include <cmath>

#include "context_corimp_fit.h"
#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/impute/mask_checks.h"
#include "corimp/nn/loss.h"
#include "saved_settings.h"

namespace corimp {
namespace {

using Index = Eigen::Index;

/// The smallest sigma an ensemble reports: where every member clamps to an action bound their spread is
/// exactly 0, and a 0 would make the calibration scale (and the claimed certainty) unbounded.
constexpr float kMinEnsembleStd = 1e-3f;
}  // namespace

const std::vector<std::string>& uncertaintyNames() {
  static const std::vector<std::string> names = {"none", "gaussian", "ensemble"};
  return names;
}

Uncertainty parseUncertainty(const std::string& name) {
  return enumNamed<Uncertainty>(name, uncertaintyNames(), "uncertainty");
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
      for (Index j = 0; j < actionDim_; ++j) (*std)(i, j) = std::exp(0.5f * nn::boundedLogVariance(logVariance(i, j)));
  }
  *std *= static_cast<float>(report_.std_scale);
}

void ContextCorimpImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                 const FitProgress& progress) {
  ContextCorimpFit(*this, actions, mask, context, progress).run();  // context_corimp_fit.h: the steps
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
  // context_dim columns, and their s' - s with transition_deltas
  contextMean_ = features > 0 ? loadRow(state, "context_mean", features, false, name()) : RowVectorF();
  contextStd_ = features > 0 ? loadRow(state, "context_std", features, true, name()) : RowVectorF();
  contextDim_ = k;
  for (const char* key : {"action_mean", "action_std"})
    if (!state.arrays.count(key))
      throw Error(name() + ": model has no '" + key +
                  "' array (a model from before the fit standardised the actions: fit it again)");
  actionMean_ = loadRow(state, "action_mean", actionDim_, false, name());
  actionStd_ = loadRow(state, "action_std", actionDim_, true, name());
  config_.bounds = loadBounds(state, name());
  config_.bounds.requireDims(actionDim_, name());
  report_ = ContextCorimpReport{};
  forEachSavedSetting(*this, [&](const char* key, auto& field) { loadSetting(state, key, field, name()); });
  const auto uncertainty = state.attributes.find("uncertainty");
  config_.uncertainty = Uncertainty::None;
  int members = 1;
  if (state.attributes.count("members")) loadSetting(state, "members", members, name());
  if (members < 1 || members > kMaxContextMembers)
    throw Error(name() + ": model has " + std::to_string(members) + " mean networks, expected 1 to " +
                std::to_string(kMaxContextMembers));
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
