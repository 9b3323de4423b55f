#include "corimp/impute/imputer.h"

namespace corimp {

void Imputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                        const Eigen::Ref<const RowVectorF>& context) const {
  const MatrixF actions = row;
  const ActionMask mask = observed;
  row = impute(actions, mask, MatrixF(context)).row(0);
}

}  // namespace corimp
