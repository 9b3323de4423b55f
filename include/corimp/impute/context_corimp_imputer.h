#pragma once
// corimp's own extension of CORIMP. The paper's MLP sees only the never-missing action dims and
// serves one fixed missing set. Robots log their state reliably, and the state transition (s, s')
// largely determines the action that caused it (inverse dynamics), so this model also sees the
// context (e.g. s and s'), and it takes every observed action dim plus the row's mask as input, so
// one model serves any missing set: block, entry or burst drop-outs, and the unknown sets a live
// node meets.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "corimp/impute/action_bounds.h"
#include "corimp/impute/early_stopping.h"
#include "corimp/impute/imputer.h"
#include "corimp/nn/mlp.h"

namespace corimp {

/// \brief Whether and how corimp_ctx says how sure each filled entry is.
enum class Uncertainty {
  None,      ///< a mean only
  Gaussian,  ///< a second network gives each entry's log-variance, fitted to the mean network's residuals
             ///< by the Gaussian likelihood
  Ensemble,  ///< `ensemble_members` mean networks from different seeds; their mean, sigma from their spread
};
/// "none", "gaussian", "ensemble", in enum order.
const std::vector<std::string>& uncertaintyNames();
/// Throws Error listing the names if `name` is none of them.
Uncertainty parseUncertainty(const std::string& name);

/// \brief corimp_ctx's settings: CORIMP's training, but a narrower network and a faster learning rate.
struct ContextCorimpConfig {
  std::uint64_t seed = 0;  ///< split, weight init, mask draws and shuffles
  ActionBounds bounds;     ///< outputs are clamped to these; unknown = no clamp (datasetActionBounds)
  int hidden = 256;        ///< width of each of the two hidden layers
  /// Adam 1e-3 on batches of 256 (walker2d-medium, 2 dims at rate 0.5: RMSE 0.139 with CORIMP's 1024, 0.113
  /// with 256: four times the updates per epoch); CORIMP's Huber, patience and epoch cap
  EarlyStoppingConfig training{1e-3f, 256};
  Uncertainty uncertainty = Uncertainty::None;
  int ensemble_members = 5;  ///< networks of Uncertainty::Ensemble
  /// Without Uncertainty::Ensemble: mean networks from different seeds whose mean fills the entries (a deep
  /// ensemble's mean). With Uncertainty::Gaussian, two more networks each fit half the training rows, and the
  /// variance network learns each row's error from the one that never saw it (cross-fitted residuals).
  int mean_networks = 1;
  /// Train on every row's observed entries (with more of them hidden at random as inputs), not on the
  /// complete rows only: at a drop rate of 0.9 the complete rows are a tenth of the data.
  bool partial_rows = false;
  /// The context is a transition (s, s'), its two halves alike: the network also sees s' - s, standardised
  /// like the other columns. The change a step's action caused is what pins the action down, and it is
  /// small against the range of s and s' (walker2d-medium, 2 dims at rate 0.5: RMSE 0.114 -> 0.098 in PyTorch).
  bool transition_deltas = false;
};

/// \brief How a ContextCorimpImputer fit went (losses and RMSE over the entries the masks hid).
struct ContextCorimpReport : FitReport {
  int mask_patterns = 0;  ///< distinct missing sets seen in the data, sampled in training
  /// With uncertainty: the factor sigma is multiplied by, the one that brings the validation split's
  /// shares within 1 and 2 sigma nearest to a Gaussian's 68.3% and 95.4%.
  double std_scale = 1.0;
  /// With uncertainty: the share of the test split's hidden entries within 1 and 2 sigma of the mean
  /// (68% and 95% for a calibrated Gaussian).
  double test_within_1std = 0.0, test_within_2std = 0.0;
  int variance_epochs = 0;               ///< Gaussian: epochs of the variance network
  double variance_validation_nll = 0.0;  ///< Gaussian: its best validation negative log-likelihood
};

/// \brief MLP [a * m, m, standardised context] -> a, trained on complete rows with masks drawn from
/// the data's own missing sets; fills the missing entries of each row from whatever that row has.
///
/// Training follows the paper otherwise: complete rows only, random 70/15/15 split, Adam, Huber loss
/// (on the masked-out entries), early stopping on validation loss with best weights restored, output
/// clamped to the action bounds. No dropout: the random masks regularise.
///
/// Gaussian uncertainty trains the mean network exactly as without, then a variance network of the same
/// shape on its residuals (the mean held fixed: trained together, the likelihood pulls the mean towards
/// the easy rows, and on halfcheetah the RMSE doubled). Either kind of sigma is then rescaled once on the
/// validation split (ContextCorimpReport::std_scale) to a Gaussian's coverage. With partial_rows every row with an
/// observed entry trains.
class ContextCorimpImputer : public Imputer {
 public:
  explicit ContextCorimpImputer(const ContextCorimpConfig& config = {});

  std::string name() const override { return "corimp_ctx"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;

  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override;
  bool realTimeRow() const override { return true; }

  bool givesStd() const override { return config_.uncertainty != Uncertainty::None; }
  MatrixF imputeWithStd(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                        MatrixF& std) const override;
  void imputeRowWithStd(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                        const Eigen::Ref<const RowVectorF>& context, Eigen::Ref<RowVectorF> std) const override;

  /// context columns the model was fitted with (0 = actions only)
  Eigen::Index contextDim() const { return contextDim_; }
  const ContextCorimpReport& trainingReport() const { return report_; }
  /// The training report, with mask_patterns and context_columns as details.
  std::optional<FitReport> fitReport() const override;

 private:
  friend class ContextCorimpFit;  // the fit's steps (src/core/impute/context_corimp_fit.h)
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
             const FitProgress& progress) override;
  /// Calls visit(attribute name, field) for every option and report field the model file keeps
  /// besides the network's shape; save() and load() both walk it. `self` is *this, const to save.
  template <class Self, class Visit>
  static void forEachSavedSetting(Self& self, Visit&& visit);
  nn::Mlp buildNetwork(std::uint64_t seed) const;
  nn::Mlp buildVarianceNetwork(std::uint64_t seed) const;
  int members() const {
    return config_.uncertainty == Uncertainty::Ensemble ? config_.ensemble_members : config_.mean_networks;
  }
  /// writes the network input of one row into `input` (1 x inputWidth)
  void encodeRow(const float* action, const std::uint8_t* mask, const float* context, float* input) const;
  /// context columns the network sees: the context, then s' - s with transition_deltas
  Eigen::Index featureDim() const { return contextMean_.size(); }
  /// network inputs per row: [a * m, m, standardised features]
  Eigen::Index inputWidth() const { return 2 * actionDim_ + featureDim(); }
  /// feature `c` of a context row (no standardisation)
  float feature(const float* context, Eigen::Index c) const;
  /// The networks' mean for each row of `input`, and their sigma into `std` when it is non-null (only
  /// with uncertainty), both standardised; allocates nothing.
  void predict(const Eigen::Ref<const MatrixF>& input, Eigen::Ref<MatrixF> mean, Eigen::Ref<MatrixF>* std) const;
  /// impute()'s work: every incomplete row through predict, sigma into `std` when it is non-null.
  MatrixF fill(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, MatrixF* std) const;
  void fillRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
               const Eigen::Ref<const RowVectorF>& context, Eigen::Ref<RowVectorF>* std) const;
  void requireFitted() const;
  /// entry `j` of a standardised mean (and sigma) in action units, the mean clamped to the bounds
  float toAction(Eigen::Index j, float standardised) const {
    return config_.bounds.clamp(j, actionMean_[j] + actionStd_[j] * standardised);
  }

  ContextCorimpConfig config_;
  Eigen::Index actionDim_ = 0;
  Eigen::Index contextDim_ = 0;
  RowVectorF contextMean_, contextStd_;          ///< standardisation of the features (featureDim columns)
  RowVectorF actionMean_, actionStd_;            ///< standardisation of the actions (inputs and targets)
  mutable std::vector<nn::Mlp> networks_;        // the mean (one per ensemble member); forward passes reuse
                                                 // their buffers (not thread-safe)
  mutable std::optional<nn::Mlp> variance_;      ///< Uncertainty::Gaussian's log-variance network
  mutable MatrixF rowInput_, rowMean_, rowStd_;  ///< imputeRow's buffers, sized once
  ContextCorimpReport report_;
};

}  // namespace corimp
