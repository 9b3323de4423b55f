#pragma once
// Imputation error measured where it matters: only over the entries that were missing.

#include <vector>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief Root-mean-square error over missing entries, overall and per action dimension.
struct RmseReport {
  double overall = 0.0;         ///< over every missing entry; 0 when nothing is missing
  std::vector<double> per_dim;  ///< per dimension; NaN where that dim has no missing entry
  std::vector<long> missing;    ///< missing entries per dimension that were scored
  long unknown_truth = 0;       ///< missing entries left out because the truth itself was not observed there
};

/// RMSE of `imputed` against `truth` over the entries where `mask` is 0 and `truthObserved` is 1 (a
/// converter's stale entries hold 0.0 in the truth file too: scoring them would measure nothing); an empty
/// `truthObserved` means every truth entry is known. Throws Error on shape mismatch.
RmseReport missingRmse(const MatrixF& imputed, const MatrixF& truth, const ActionMask& mask,
                       const ActionMask& truthObserved = ActionMask());

}  // namespace corimp
