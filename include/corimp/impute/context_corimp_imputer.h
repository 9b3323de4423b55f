#pragma once
// corimp's own extension of CORIMP. The paper's MLP sees only the never-missing action dims and
// serves one fixed missing set. Robots log their state reliably, and the state transition (s, s')
// largely determines the action that caused it (inverse dynamics), so this model also sees the
// context (e.g. s and s'), and it takes every observed action dim plus the row's mask as input, so
// one model serves any missing set: block, entry or burst drop-outs, and the unknown sets a live
// node meets.

#include <cstdint>
#include <optional>
#include <vector>

#include "corimp/impute/early_stopping.h"
#include "corimp/impute/imputer.h"
#include "corimp/nn/mlp.h"

namespace corimp {

/// \brief corimp_ctx's settings: CORIMP's training, but a narrower network and a faster learning rate.
struct ContextCorimpConfig {
  std::uint64_t seed = 0;     ///< split, weight init, mask draws and shuffles
  float action_low = -1.0f;   ///< outputs are clamped to [action_low, action_high]
  float action_high = 1.0f;
  int hidden = 256;           ///< width of each of the two hidden layers
  EarlyStoppingConfig training{1e-3f};  ///< Adam 1e-3; CORIMP's batch, Huber, patience and epoch cap
};

/// \brief How a ContextCorimpImputer fit went (losses and RMSE over the entries the masks hid).
struct ContextCorimpReport : FitReport {
  int mask_patterns = 0;  ///< distinct missing sets seen in the data, sampled in training
};

/// \brief MLP [a * m, m, standardised context] -> a, trained on complete rows with masks drawn from
/// the data's own missing sets; fills the missing entries of each row from whatever that row has.
///
/// Training follows the paper otherwise: complete rows only, random 70/15/15 split, Adam, Huber loss
/// (on the masked-out entries), early stopping on validation loss with best weights restored, output
/// clamped to the action bounds. No dropout: the random masks regularise.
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

  /// context columns the model was fitted with (0 = actions only)
  Eigen::Index contextDim() const { return contextMean_.size(); }
  const ContextCorimpReport& trainingReport() const { return report_; }
  /// The training report, with mask_patterns and context_columns as details.
  std::optional<FitReport> fitReport() const override;

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
             const FitProgress& progress) override;
  /// Calls visit(attribute name, field) for every option and report field the model file keeps
  /// besides the network's shape; save() and load() both walk it. `self` is *this, const to save.
  template <class Self, class Visit>
  static void forEachSavedSetting(Self& self, Visit&& visit);
  nn::Mlp buildNetwork(std::uint64_t seed) const;
  /// writes the network input of one row into `input` (1 x inputWidth)
  void encodeRow(const float* action, const std::uint8_t* mask, const float* context, float* input) const;
  void requireFitted() const;

  ContextCorimpConfig config_;
  Eigen::Index actionDim_ = 0;
  RowVectorF contextMean_, contextStd_;  ///< standardisation of the context columns
  mutable std::optional<nn::Mlp> network_;  // forward passes reuse its buffers (not thread-safe)
  mutable MatrixF rowInput_;               ///< imputeRow's input, sized once
  ContextCorimpReport report_;
};

}  // namespace corimp
