#include "corimp/impute/imputer.h"

#include "corimp/data/error.h"

namespace corimp {

void Imputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                        const Eigen::Ref<const RowVectorF>& context) const {
  if (usesTime())
    throw Error(name() + " fills an entry from its neighbours in time, not from its row alone" +
                (windowRows() > 0 ? std::string(" (imputeInWindow)") : "; " + noWindowReason()));
  const MatrixF actions = row;
  const ActionMask mask = observed;
  row = impute(actions, mask, MatrixF(context)).row(0);
}

MatrixF Imputer::imputeWithStd(const MatrixF&, const ActionMask&, const MatrixF&, MatrixF&) const {
  throw Error(name() + ": this imputer gives no standard deviations (only corimp_ctx fitted with --uncertainty does)");
}

void Imputer::imputeRowWithStd(Eigen::Ref<RowVectorF>, const Eigen::Ref<const RowMask>&,
                               const Eigen::Ref<const RowVectorF>&, Eigen::Ref<RowVectorF>) const {
  throw Error(name() + ": this imputer gives no standard deviations (only corimp_ctx fitted with --uncertainty does)");
}

void Imputer::imputeInWindow(Eigen::Ref<MatrixF>, const Eigen::Ref<const ActionMask>&, const Eigen::Ref<const MatrixF>&,
                             Eigen::Index) const {
  throw Error(name() + ": this imputer repairs rows alone (imputeRow), not from a window of rows");
}

}  // namespace corimp
