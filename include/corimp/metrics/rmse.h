#pragma once
// Imputation error measured where it matters: only over the entries that were missing.

#include <vector>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief Root-mean-square error over missing entries, overall and per action dimension.
struct RmseReport {
  double overall = 0.0;         ///< over every missing entry; 0 when nothing is missing
  std::vector<double> per_dim;  ///< per dimension; NaN where that dim has no missing entry
  std::vector<long> missing;    ///< missing entries per dimension
};

/// RMSE of `imputed` against `truth` over the entries where `mask` is 0; throws Error on shape mismatch.
RmseReport missingRmse(const MatrixF& imputed, const MatrixF& truth, const ActionMask& mask);

}  // namespace corimp
