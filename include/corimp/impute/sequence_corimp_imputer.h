#pragma once
// corimp_seq: a learned repair that uses time. On a real robot's log the efforts are smooth at the
// robot's rate, so interpolating a dropped channel between its observed neighbours is already close;
// what interpolation cannot know is how the torque moved inside the gap. That the other joints'
// torques and the state tell: their own deviation from a straight line over the same gap, and how the
// state moved around the step. corimp_seq learns that correction on top of interpolation (or hold-last,
// live), for every missing entry, from the data's observed entries with gaps drawn like the data's own.

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "corimp/impute/action_bounds.h"
#include "corimp/impute/early_stopping.h"
#include "corimp/impute/imputer.h"
#include "corimp/nn/mlp.h"

namespace corimp {

/// \brief Which neighbours in time a repair may read: offline both, live causal the past only, live
/// delayed the past and the next step.
enum class TimeView { Both, Past, NextStep };
/// "both", "past", "next_step", in enum order.
const std::vector<std::string>& timeViewNames();
/// Throws Error listing the names if `name` is none of them.
TimeView parseTimeView(const std::string& name);

/// \brief What maps corimp_seq's inputs to an entry's deviation from its base: an MLP, or per action dim a ridge
/// regression (closed form, its penalty picked on the validation entries). On a real arm's log (the Franka bags,
/// about 1,000 rows) the linear map generalises to a bag it never saw where the MLP does not: under impedance
/// control a torque's change is close to linear in the state's change (docs/results/real/held_out.md).
enum class SequenceModel { Mlp, Ridge };
/// "mlp", "ridge", in enum order.
const std::vector<std::string>& sequenceModelNames();
/// Throws Error listing the names if `name` is none of them.
SequenceModel parseSequenceModel(const std::string& name);

/// \brief corimp_seq's settings: corimp_ctx's network and training.
struct SequenceCorimpConfig {
  std::uint64_t seed = 0;  ///< split, weight init, gap and mask draws, shuffles
  ActionBounds bounds;     ///< outputs are clamped to these; unknown = no clamp
  int hidden = 256;        ///< width of each of the two hidden layers
  EarlyStoppingConfig training{1e-3f, 256};
  TimeView view = TimeView::Both;
  SequenceModel model = SequenceModel::Mlp;
};

/// \brief Per missing entry (row i, dim j): the base is j's linear interpolation between its observed
/// neighbours in the episode (hold-last with TimeView::Past; the column mean with no neighbour), and an
/// MLP (or per dim a ridge map, SequenceModel) predicts the entry's deviation from it, in units of the dim's one-step
/// change, from: which dim, every observed dim's deviation from its own line over j's gap, the context's deviation from
/// its line over the gap, the gap's length on both sides and j's values there. Only deviations: on the Franka logs
/// (1,464 rows) the raw values, the raw state and the state's one-step changes around i made the network
/// fit its training entries and nothing else (RMSE 0.139 -> 0.160 Nm with them; docs/results/real).
///
/// fit(): every observed entry of the 70% training rows is a target, with a gap around it drawn from the
/// lengths of the data's own runs of missing entries and the row's other dims hidden like a missing set of
/// the data; the MLP: Adam, Huber loss, early stopping on the validation rows' entries, best weights restored;
/// the ridge map: least squares on 8 such draws of each entry, the penalty picked on the validation entries.
/// Rows are steps in time order; episodes (fit and imputeEpisodes) are never crossed.
class SequenceCorimpImputer : public Imputer {
 public:
  explicit SequenceCorimpImputer(const SequenceCorimpConfig& config = {});

  std::string name() const override { return "corimp_seq"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  MatrixF imputeEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                         const Episodes& episodes) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;

  /// \name Real-Time Safe Functions
  ///@{
  /// A live node's history: kWindowRows rows with TimeView::Past (a causal node) and NextStep (a delayed node,
  /// which also gives the step after the row), 0 with Both (no live path: it reads the whole gap's future).
  bool usesTime() const override { return true; }
  Eigen::Index windowRows() const override { return config_.view == TimeView::Both ? 0 : kWindowRows; }
  Eigen::Index windowLookahead() const override { return config_.view == TimeView::NextStep ? 1 : 0; }
  bool realTimeRow() const override { return windowRows() > 0; }
  std::string noWindowReason() const override {
    return "for a live node fit it with --time-view past (context_mode causal) or next_step (delayed)";
  }
  /// Fills the missing entries of row `row` of a window of recent rows (oldest first, one episode; a live
  /// node's history) from it and the rows before it (and with NextStep the one after it). Allocates nothing
  /// after its first call.
  void imputeInWindow(Eigen::Ref<MatrixF> actions, const Eigen::Ref<const ActionMask>& mask,
                      const Eigen::Ref<const MatrixF>& context, Eigen::Index row) const override;
  ///@}
  /// history a live repair keeps: 64 steps (2 s at a Franka's 30 Hz); an older last value is no neighbour
  static constexpr Eigen::Index kWindowRows = 64;

  TimeView view() const { return config_.view; }
  Eigen::Index contextDim() const { return contextDim_; }
  Eigen::Index actionDim() const { return actionDim_; }
  std::optional<FitReport> fitReport() const override { return report_; }

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
             const FitProgress& progress) override;
  void learnEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const Episodes& episodes,
                     const FitProgress& progress) override;
  nn::Mlp buildNetwork(std::uint64_t seed) const;
  /// \brief Entries (row, dim) with one fixed gap draw each: their inputs, targets and bases.
  struct DrawnEntries {
    std::vector<std::pair<Eigen::Index, Eigen::Index>> entries;
    MatrixF input, target;
    std::vector<float> base;
  };
  /// one training draw of an entry: writes its input and target (in one-step changes), returns its base
  using DrawEntry = std::function<float(std::pair<Eigen::Index, Eigen::Index>, std::mt19937_64&, float*, float&)>;
  void fitMlp(const std::vector<std::pair<Eigen::Index, Eigen::Index>>& train, const DrawnEntries& validation,
              const DrawEntry& draw, std::mt19937_64& rng, const FitProgress& progress);
  /// per dim a ridge map on a few gap draws of each of its training entries, the penalty the one of the lowest
  /// squared error on the dim's validation entries
  void fitRidge(const std::vector<std::pair<Eigen::Index, Eigen::Index>>& train, const DrawnEntries& validation,
                const DrawEntry& draw, std::mt19937_64& rng);
  /// the model's output (deviation from the base) for each row of `input`, entry `entries[r]`'s
  MatrixF outputs(const MatrixF& input, const std::vector<std::pair<Eigen::Index, Eigen::Index>>& entries) const;
  void requireFitted() const;
  Eigen::Index inputWidth() const;

  /// \brief Where entry (i, j) sits in time: its episode's rows and j's observed neighbours (-1: none).
  struct EntryPlace {
    Eigen::Index begin, end, row, dim, previous, next;
  };
  /// Writes entry `at`'s network input into `input` and returns its base; `rowMask` says which dims are
  /// observed at the entry's row (rows around it read `mask`).
  float encode(const Eigen::Ref<const MatrixF>& actions, const Eigen::Ref<const ActionMask>& mask,
               const Eigen::Ref<const MatrixF>& context, const std::uint8_t* rowMask, const EntryPlace& at,
               float* input) const;
  /// the deviation from its base, in one-step changes, of an entry of action dim `dim` from its input: the ridge
  /// map's (the MLP's comes from a batch of inputs through network_)
  float ridgeOutput(Eigen::Index dim, const float* input) const {
    return ridgeWeights_.row(dim).dot(Eigen::Map<const RowVectorF>(input, ridgeWeights_.cols())) + ridgeBias_[dim];
  }
  bool fitted() const { return network_.has_value() || ridgeWeights_.size() > 0; }
  /// the filled value of entry `at` from its base and the model's output
  float toAction(const EntryPlace& at, float base, float output) const {
    return config_.bounds.clamp(at.dim, base + stepStd_[at.dim] * output);
  }

  SequenceCorimpConfig config_;
  Eigen::Index actionDim_ = 0, contextDim_ = 0;
  RowVectorF actionMean_, actionStd_, stepStd_;  ///< per action dim; stepStd_: of one-step changes
  RowVectorF contextStepStd_;                    ///< per context column, of one-step changes
  mutable std::optional<nn::Mlp> network_;       // forward passes reuse its buffers (not thread-safe)
  MatrixF ridgeWeights_;                         ///< SequenceModel::Ridge: per action dim (row), over the input
  RowVectorF ridgeBias_;                         ///< SequenceModel::Ridge: per action dim
  mutable MatrixF rowInput_;                     ///< imputeInWindow's inputs, sized once
  FitReport report_;
};

}  // namespace corimp
