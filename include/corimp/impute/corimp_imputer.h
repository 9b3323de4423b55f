#pragma once
// CORIMP (paper section 4): an MLP trained on the complete rows maps the never-missing action dims
// (C_available) to the sometimes-missing ones (C_missing); imputing is a batched forward pass.

#include <optional>
#include <vector>

#include "corimp/impute/imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/nn/mlp.h"

namespace corimp {

/// \brief How a CORIMP fit went; also restored by load() from the model file.
struct CorimpTrainingReport {
  int epochs = 0;                     ///< epochs run
  int best_epoch = 0;                 ///< 1-based epoch whose weights were kept
  bool stopped_early = false;         ///< patience ran out before corimp_max_epochs
  double best_validation_loss = 0.0;  ///< Huber loss of the kept weights on the validation split
  double test_rmse = 0.0;             ///< RMSE over the test split's C_missing entries, kept weights
  Eigen::Index train_rows = 0;
  Eigen::Index validation_rows = 0;
  Eigen::Index test_rows = 0;
  double train_seconds = 0.0;         ///< time in training batches (forward, backward, Adam)
  double rows_per_second = 0.0;       ///< training rows processed per train_seconds
};

/// \brief The paper's correlation-driven imputer: |C_available| -> h -> h -> |C_missing| MLP.
///
/// fit(): C_missing = dims missing in at least one row, C_available = the others; trains on the
/// complete rows only (random 70/15/15 split), Adam, Huber loss, early stopping on the validation
/// loss, best weights restored. impute(): fills mask==0 entries; a row missing a C_available dim is
/// an Error, since the network has no input for it. `context` is not used (the paper's model sees
/// actions only).
class CorimpImputer : public Imputer {
 public:
  explicit CorimpImputer(const ImputerOptions& options = {});

  std::string name() const override { return "corimp"; }
  void fit(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) override;
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;
  /// One row through the network with preallocated buffers; a row missing a C_available dim is an Error.
  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override;
  bool realTimeRow() const override { return true; }
  std::vector<Eigen::Index> requiredObservedDims() const override { return inputDims_; }

  /// C_available, ascending: the network's inputs.
  const std::vector<Eigen::Index>& inputDims() const { return inputDims_; }
  /// C_missing, ascending: the network's outputs.
  const std::vector<Eigen::Index>& outputDims() const { return outputDims_; }
  const CorimpTrainingReport& trainingReport() const { return report_; }

 private:
  /// Calls visit(attribute name, field) for every option and report field the model file keeps
  /// besides the network's shape; save() and load() both walk it. `self` is *this, const to save.
  template <class Self, class Visit>
  static void forEachSavedSetting(Self& self, Visit&& visit);
  nn::Mlp buildNetwork(std::uint64_t seed) const;
  const nn::Mlp& fittedNetwork() const;
  /// network outputs for every row of `inputs`, in batches of corimp_batch rows
  MatrixF predict(const MatrixF& inputs) const;

  ImputerOptions options_;
  Eigen::Index actionDim_ = 0;
  std::vector<Eigen::Index> inputDims_;
  std::vector<Eigen::Index> outputDims_;
  // mutable: forward passes reuse the network's buffers; impute() is logically const (not thread-safe)
  mutable std::optional<nn::Mlp> network_;
  mutable MatrixF rowInput_;  ///< imputeRow's 1 x |C_available| network input, sized at its first call
  CorimpTrainingReport report_;
};

}  // namespace corimp
