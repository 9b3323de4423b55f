#include "corimp/impute/mean_imputer.h"

#include "corimp/data/error.h"
#include "corimp/impute/mask_checks.h"

namespace corimp {

void MeanImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF&, const FitProgress&) {
  requireMaskShape(name(), actions, mask);
  // Accumulate in double: a float sum over 1M rows loses digits.
  const MatrixD observed = (mask.array() != 0).select(actions, 0.0f).cast<double>();
  const VectorD counts = mask.cast<double>().colwise().sum().transpose();
  means_.resize(actions.cols());
  for (Eigen::Index j = 0; j < actions.cols(); ++j) {
    if (counts[j] == 0) throw Error("mean: action dim " + std::to_string(j) + " has no observed value to average");
    means_[j] = static_cast<float>(observed.col(j).sum() / counts[j]);
  }
}

MatrixF MeanImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF&) const {
  requireMaskShape(name(), actions, mask);
  requireActionDim(name(), actions, means_.size());
  return fillMissing(actions, mask, [this](Eigen::Index, Eigen::Index j) { return means_[j]; });
}

void MeanImputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                            const Eigen::Ref<const RowVectorF>&) const {
  if (row.size() != means_.size() || observed.size() != row.size())
    throw Error("mean: row has " + std::to_string(row.size()) + " dims (mask " + std::to_string(observed.size()) +
                "), the model was fitted on " + std::to_string(means_.size()));
  for (Eigen::Index j = 0; j < row.size(); ++j)
    if (!observed[j]) row[j] = means_[j];
}

ModelState MeanImputer::save() const { return ModelState{{{"means", MatrixF(means_)}}, {{"method", name()}}}; }

void MeanImputer::load(const ModelState& state) {
  const MatrixF& means = state.array("means");
  if (means.rows() != 1) throw Error("mean: model array 'means' must be a single row");
  means_ = means.row(0);
}

}  // namespace corimp
