#include "corimp/impute/zero_imputer.h"

#include "corimp/data/error.h"
#include "corimp/impute/mask_checks.h"

namespace corimp {

void ZeroImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF&, const FitProgress&) {
  requireMaskShape(name(), actions, mask);
}

MatrixF ZeroImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF&) const {
  requireMaskShape(name(), actions, mask);
  return fillMissing(actions, mask, [](Eigen::Index, Eigen::Index) { return 0.0f; });
}

void ZeroImputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                            const Eigen::Ref<const RowVectorF>&) const {
  if (observed.size() != row.size())
    throw Error("zero: row has " + std::to_string(row.size()) + " dims, mask " + std::to_string(observed.size()));
  for (Eigen::Index j = 0; j < row.size(); ++j)
    if (!observed[j]) row[j] = 0.0f;
}

ModelState ZeroImputer::save() const { return ModelState{{}, {{"method", name()}}}; }

void ZeroImputer::load(const ModelState&) {}

}  // namespace corimp
