#pragma once
// The paper's "LR" baseline: scikit-learn 1.2 IterativeImputer with BayesianRidge, reproduced exactly
// (same answers within float rounding) but pattern-grouped so that a million rows take milliseconds.

#include <vector>

#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief IterativeImputer(estimator=BayesianRidge(), max_iter, tol, initial_strategy='mean',
/// imputation_order='ascending', skip_complete=False, sample_posterior=False), no clipping.
///
/// fit() learns what sklearn's fit_transform learns: the column means and the sequence of
/// (feature, regression on all other features) steps, round after round, until the matrix infinity
/// norm (largest row-wise sum) of one round's change drops below tol * max |observed value|.
/// impute() is sklearn's transform(): mean-fill with the fitted means, then replay the sequence.
/// Applied to the fit data it returns exactly fit_transform's result.
///
/// Speed: rows are grouped by mask pattern. Within a pattern the observed columns never change, so
/// each pattern keeps its Gram matrix and only the row/column of the feature just re-imputed is
/// recomputed; each regression is then a p x p problem (see BayesianRidge). Internally all values are
/// double, as in sklearn on float64 input.
class MiceImputer : public Imputer {
 public:
  explicit MiceImputer(int max_iter = 10, double tol = 1e-3);

  std::string name() const override { return "mice"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;

  /// transform() of one row: mean-fill, then every step of the sequence whose feature the row misses,
  /// in order — the same arithmetic as impute(), so the same values.
  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override;
  bool realTimeRow() const override { return true; }

  /// Rounds run by fit (sklearn's nIter_); fewer than max_iter when the tolerance was reached.
  int rounds() const { return rounds_; }

  /// \brief One learned step: `feature` := intercept + coef . (all other features, ascending index).
  struct Step {
    Eigen::Index feature = 0;
    VectorD coef;
    double intercept = 0.0;
  };
  const std::vector<Step>& sequence() const { return sequence_; }

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const FitProgress&) override;
  int maxIter_;
  double tol_;
  VectorD means_;  ///< initial imputation; empty until fitted
  std::vector<Step> sequence_;
  int rounds_ = 0;
  mutable VectorD rowValues_;  ///< imputeRow's working row (double, as impute's), sized at its first call
};

}  // namespace corimp
