#include "corimp/impute/zero_imputer.h"

#include "corimp/impute/mask_checks.h"

namespace corimp {

void ZeroImputer::fit(const MatrixF& actions, const ActionMask& mask, const MatrixF&) {
  requireMaskShape(name(), actions, mask);
}

MatrixF ZeroImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF&) const {
  requireMaskShape(name(), actions, mask);
  return fillMissing(actions, mask, [](Eigen::Index, Eigen::Index) { return 0.0f; });
}

ModelState ZeroImputer::save() const { return ModelState{{}, {{"method", name()}}}; }

void ZeroImputer::load(const ModelState&) {}

}  // namespace corimp
