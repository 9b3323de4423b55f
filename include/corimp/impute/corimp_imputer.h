#pragma once
// CORIMP (paper section 4): an MLP trained on the complete rows maps the never-missing action dims
// (C_available) to the sometimes-missing ones (C_missing); imputing is a batched forward pass.

#include <cstdint>
#include <optional>
#include <vector>

#include "corimp/impute/action_bounds.h"
#include "corimp/impute/early_stopping.h"
#include "corimp/impute/imputer.h"
#include "corimp/nn/mlp.h"

namespace corimp {

/// \brief CORIMP's settings; the defaults are the paper's (section 4) but for the epoch cap.
struct CorimpConfig {
  std::uint64_t seed = 0;  ///< split, weight init, dropout masks and shuffles
  /// outputs are clamped to these (the paper's action range); unknown = no clamp (datasetActionBounds)
  ActionBounds bounds;
  int hidden = 1024;  ///< width of each of the two hidden layers
  float dropout = 0.1f;
  EarlyStoppingConfig training;  ///< Adam 1e-4, batch 1024, Huber delta 1, patience 35
};

/// \brief How a CORIMP fit went; also restored by load() from the model file.
using CorimpTrainingReport = FitReport;

/// \brief The paper's correlation-driven imputer: |C_available| -> h -> h -> |C_missing| MLP.
///
/// fit(): C_missing = dims missing in at least one row, C_available = the others; trains on the
/// complete rows only (random 70/15/15 split), Adam, Huber loss, early stopping on the validation
/// loss, best weights restored. impute(): fills mask==0 entries; a row missing a C_available dim is
/// an Error, since the network has no input for it (fillsRow says which rows it can fill). `context` is
/// not used (the paper's model sees actions only).
///
/// Units: inputs and targets are standardised per dim on the training rows (kept in the model file), so
/// a robot's torques in Nm train like D4RL's actions in [-1, 1]; outputs are clamped to the known bounds.
/// Rows where every dim is missing (a log's own gaps) do not count towards C_missing.
class CorimpImputer : public Imputer {
 public:
  explicit CorimpImputer(const CorimpConfig& config = {});

  std::string name() const override { return "corimp"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;
  /// One row through the network with preallocated buffers; a row missing a C_available dim is an Error.
  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override;
  bool realTimeRow() const override { return true; }
  std::vector<Eigen::Index> requiredObservedDims() const override { return inputDims_; }
  bool fillsRow(const Eigen::Ref<const RowMask>& observed) const override;

  /// C_available, ascending: the network's inputs.
  const std::vector<Eigen::Index>& inputDims() const { return inputDims_; }
  /// C_missing, ascending: the network's outputs.
  const std::vector<Eigen::Index>& outputDims() const { return outputDims_; }
  const CorimpTrainingReport& trainingReport() const { return report_; }
  std::optional<FitReport> fitReport() const override { return report_; }

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
             const FitProgress& progress) override;
  /// Calls visit(attribute name, field) for every option and report field the model file keeps
  /// besides the network's shape; save() and load() both walk it. `self` is *this, const to save.
  template <class Self, class Visit>
  static void forEachSavedSetting(Self& self, Visit&& visit);
  nn::Mlp buildNetwork(std::uint64_t seed) const;
  const nn::Mlp& fittedNetwork() const;
  /// network outputs for every row of `inputs` (standardised), in batches of config_.training.batch rows,
  /// standardised too
  MatrixF predict(const MatrixF& inputs) const;
  /// the filled value of output `c` from the network's standardised output: in action units, clamped
  float toAction(Eigen::Index c, float standardised) const;

  CorimpConfig config_;
  Eigen::Index actionDim_ = 0;
  std::vector<Eigen::Index> inputDims_;
  std::vector<Eigen::Index> outputDims_;
  RowVectorF inputMean_, inputStd_, outputMean_, outputStd_;  ///< the standardisation, from the training rows
  // mutable: forward passes reuse the network's buffers; impute() is logically const (not thread-safe)
  mutable std::optional<nn::Mlp> network_;
  mutable MatrixF rowInput_;  ///< imputeRow's 1 x |C_available| network input, sized at its first call
  CorimpTrainingReport report_;
};

}  // namespace corimp
