#pragma once
// Argument checks every imputer shares, so each error reads the same whichever method runs.

#include <string>

#include "corimp/data/matrix.h"

namespace corimp {

/// Throws Error naming `method` if `mask` is not shaped like `actions`.
void requireMaskShape(const std::string& method, const MatrixF& actions, const ActionMask& mask);

/// Throws Error naming `method` unless `actions` has `expected` columns.
void requireActionDim(const std::string& method, const MatrixF& actions, Eigen::Index expected);

/// Copy of `actions` with `fill(row, col)` written where the mask is 0; observed entries bit-exact.
template <typename Fill>
MatrixF fillMissing(const MatrixF& actions, const ActionMask& mask, Fill fill) {
  MatrixF out = actions;
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    for (Eigen::Index j = 0; j < out.cols(); ++j)
      if (!mask(i, j)) out(i, j) = fill(i, j);
  return out;
}

}  // namespace corimp
