#pragma once
// The models the live repair tests repair with (test_live_repair.cpp and test_state_context_repair.cpp without
// ROS, ros/test_imputer_node.cpp on topics), so they check the same known answers.

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "corimp/impute/corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/mean_imputer.h"

namespace corimp::test {

/// Mean model over 3 channels with means 0.5, 0.5, -0.25.
inline std::unique_ptr<MeanImputer> threeChannelMean() {
  MatrixF data(2, 3);
  data << 0.0f, 1.0f, -1.0f, 1.0f, 0.0f, 0.5f;
  auto imputer = std::make_unique<MeanImputer>();
  imputer->fit(data, ActionMask::Ones(2, 3), MatrixF(2, 0));
  return imputer;
}

/// CORIMP on 4 channels: a0, a1 free, a2 = (a0 + a1) / 2 and a3 = (a0 - a1) / 2 exactly, a linear case it
/// learns well; trained missing set {2, 3}, so its inputs are {0, 1}.
inline std::unique_ptr<CorimpImputer> linearCorimp() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  const Eigen::Index rows = 3000;
  MatrixF actions(rows, 4);
  ActionMask mask = ActionMask::Ones(rows, 4);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const float a0 = uniform(rng), a1 = uniform(rng);
    actions.row(i) << a0, a1, 0.5f * (a0 + a1), 0.5f * (a0 - a1);
    if (i % 3 == 0) mask.row(i).tail(2).setZero();
  }
  actions = (mask.array() != 0).select(actions, 0.0f);
  ImputerSettings options;
  options.seed = 1;
  options.hidden = 32;
  options.batch = 128;
  options.lr = 3e-3f;
  options.patience = 10;
  options.max_epochs = 300;
  auto imputer = std::make_unique<CorimpImputer>(corimpConfig(options));
  imputer->fit(actions, mask, MatrixF(rows, 0));
  return imputer;
}

/// A smooth walk on 3 channels, channel 1 a mix of the others and dropped in short runs from row 5; the state (2
/// columns) is the walk. For corimp_seq's live paths against its offline one.
struct SmoothWalk {
  explicit SmoothWalk(Eigen::Index rows) : actions(rows, 3), state(rows, 2), mask(ActionMask::Ones(rows, 3)) {
    float z0 = 0, z1 = 0;
    for (Eigen::Index i = 0; i < rows; ++i) {
      z0 += 0.1f * std::sin(0.05f * i);
      z1 += 0.1f * std::cos(0.03f * i);
      actions.row(i) << z0, z0 - 0.5f * z1, z1;
      state.row(i) << z0, z1;
      if (i >= 5 && (i * 7) % 5 < 2) mask(i, 1) = 0;
    }
    gappy = (mask.array() != 0).select(actions, 0.0f);
  }
  /// row i as a live node gets it: NaN where dropped
  std::vector<double> values(Eigen::Index i) const {
    std::vector<double> v(3);
    for (Eigen::Index j = 0; j < 3; ++j) v[j] = mask(i, j) ? actions(i, j) : std::nan("");
    return v;
  }
  std::vector<std::uint8_t> observed(Eigen::Index i) const {
    std::vector<std::uint8_t> o(3);
    for (Eigen::Index j = 0; j < 3; ++j) o[j] = mask(i, j);
    return o;
  }
  /// corimp_seq fitted on the walk with `timeView` (past, next_step), small and quick
  std::unique_ptr<Imputer> fittedCorimpSeq(const std::string& timeView, int epochs, int hidden = 16) const {
    ImputerSettings settings;
    settings.time_view = timeView;
    settings.max_epochs = epochs;
    settings.context_hidden = hidden;
    auto model = makeImputer("corimp_seq", settings);
    model->fit(gappy, mask, state);
    return model;
  }
  MatrixF actions, state, gappy;
  ActionMask mask;
};

/// \brief A test double, never a product imputer: fills missing action j with context[j] (0.5 past the
/// context's end), so a test can see which context a repair was given, and, if it gives standard
/// deviations, gives entry j the fixed `stdDev[j]`.
class ContextEchoImputer : public Imputer {
 public:
  /// `stdDev` empty: no standard deviations (givesStd() false)
  explicit ContextEchoImputer(std::vector<float> stdDev = {}) : stdDev_(std::move(stdDev)) {}

  std::string name() const override { return "context_echo"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override {
    MatrixF out = actions;
    for (Eigen::Index i = 0; i < out.rows(); ++i)
      for (Eigen::Index j = 0; j < out.cols(); ++j)
        if (!mask(i, j)) out(i, j) = j < context.cols() ? context(i, j) : 0.5f;
    return out;
  }
  ModelState save() const override { return {{}, {{"method", name()}}}; }
  void load(const ModelState&) override {}
  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override {
    for (Eigen::Index j = 0; j < row.size(); ++j)
      if (!observed[j]) row[j] = j < context.size() ? context[j] : 0.5f;
  }
  bool realTimeRow() const override { return true; }
  bool givesStd() const override { return !stdDev_.empty(); }
  void imputeRowWithStd(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                        const Eigen::Ref<const RowVectorF>& context, Eigen::Ref<RowVectorF> std) const override {
    imputeRow(row, observed, context);
    for (Eigen::Index j = 0; j < row.size(); ++j) std[j] = observed[j] ? 0.0f : stdDev_.at(j);
  }

 private:
  void learn(const MatrixF&, const ActionMask&, const MatrixF&, const FitProgress&) override {}
  std::vector<float> stdDev_;
};

}  // namespace corimp::test
