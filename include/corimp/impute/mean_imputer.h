#pragma once

#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief Fills each missing entry with its column's mean over the observed entries of the fit data.
class MeanImputer : public Imputer {
 public:
  std::string name() const override { return "mean"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;
  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override;
  bool realTimeRow() const override { return true; }

  /// per-column means learned by fit()
  const RowVectorF& means() const { return means_; }

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const FitProgress&) override;
  RowVectorF means_;
};

}  // namespace corimp
