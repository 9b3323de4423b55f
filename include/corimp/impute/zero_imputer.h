#pragma once

#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief Fills missing entries with 0.0 — what a dataset with dropped channels already holds.
class ZeroImputer : public Imputer {
 public:
  std::string name() const override { return "zero"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;
  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override;
  bool realTimeRow() const override { return true; }

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const FitProgress&) override;
};

}  // namespace corimp
