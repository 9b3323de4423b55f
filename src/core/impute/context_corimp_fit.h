#pragma once
// Private to impute/: one fit of corimp_ctx, step by step. The mean half (standardisation, the training rows'
// masks, the mean networks) is context_corimp_fit.cpp; the uncertainty half (cross-fitted fold networks, the
// variance network, sigma's calibration) is context_corimp_uncertainty.cpp.

#include <optional>
#include <random>
#include <vector>

#include "corimp/impute/complete_row_split.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "masked_targets.h"

namespace corimp {

/// networks a model may hold (a bound for corrupted files, far above any useful ensemble)
constexpr int kMaxContextMembers = 64;

/// \brief A batch of network inputs, targets (0 outside the loss mask) and the entries the loss covers.
struct ContextBatch {
  MatrixF input, target;
  ActionMask loss;

  ContextBatch(Eigen::Index rows, Eigen::Index width, Eigen::Index actionDim)
      : input(rows, width), target(rows, actionDim), loss(rows, actionDim) {}
};

/// \brief Fits a ContextCorimpImputer's networks, standardisation and report from one dataset.
///
/// The order of the steps is the order of the random draws, so it is what makes a fit repeatable bit for bit:
/// split, held-out masks, mean networks, fold networks, variance network.
class ContextCorimpFit {
 public:
  ContextCorimpFit(ContextCorimpImputer& imputer, const MatrixF& actions, const ActionMask& mask,
                   const MatrixF& context, const FitProgress& progress);
  void run();

 private:
  using Index = Eigen::Index;

  // ---- the mean (context_corimp_fit.cpp) ----
  void checkInputs() const;
  void standardiseContext();
  void standardiseActions();
  void encodeTrainingRow(Index i, ContextBatch& b, Index r, bool heldOut);
  ContextBatch fixedBatch(const std::vector<Index>& rows);
  double validationLoss();
  FitReport fitMeanNetwork(const std::vector<Index>& rows);
  void addFit(const FitReport& fit);
  std::vector<nn::Mlp> fitMeanNetworks();
  void finishReport();

  // ---- the uncertainty (context_corimp_uncertainty.cpp) ----
  std::vector<nn::Mlp> fitFoldNetworks(std::size_t meanNetworks);
  Eigen::Ref<const MatrixF> residuals(const Eigen::Ref<const MatrixF>& input, const Eigen::Ref<const MatrixF>& target,
                                      Index rows, std::vector<nn::Mlp>* folds, const std::vector<int>* rowFolds);
  void fitVarianceNetwork(std::vector<nn::Mlp>& folds);
  template <class Visit>
  void visitHidden(const ContextBatch& b, Visit&& visit);
  void calibrate();
  void scoreTest();

  const float* contextOf(Index i) const { return context_.cols() > 0 ? context_.row(i).data() : nullptr; }

  ContextCorimpImputer& self_;
  const ContextCorimpConfig& config_;
  const MatrixF& actions_;
  const ActionMask& mask_;
  const MatrixF& context_;
  const FitProgress& progress_;
  std::optional<MaskSampler> sampler_;
  std::mt19937_64 rng_;
  CompleteRowSplit split_;
  std::optional<TrainingMasks> masks_;
  std::vector<std::uint8_t> inputMask_;
  std::optional<ContextBatch> validation_, test_, batch_;
  Index batchRows_ = 0;
  MatrixF mean_, sigma_;          ///< predictions of one batch (standardised)
  MatrixF residual_, fixedMean_;  ///< the variance network's targets of one batch
};

/// The factor c for sigma that brings the shares of `standardised` (|residual| / sigma) within c and 2c
/// nearest to a Gaussian's 68.3% and 95.4%.
double coverageMatchingScale(std::vector<double> standardised);

}  // namespace corimp
