#pragma once
// Rows that share a missingness pattern are imputed the same way (same regression inputs, same KNN
// distance coordinates), so MICE and KNN both work pattern by pattern instead of row by row.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief One missingness pattern: which columns are observed, and the rows that have exactly it.
struct MaskPattern {
  std::uint64_t observed = 0;      ///< bit j set = column j observed
  std::vector<Eigen::Index> rows;  ///< ascending row indices

  bool observes(Eigen::Index column) const { return (observed >> column) & 1u; }
};

/// The distinct patterns of `mask` in order of first appearance. `source` names the input in errors:
/// more than 64 columns, or a mask entry other than 0/1.
std::vector<MaskPattern> groupByMaskPattern(const ActionMask& mask, const std::string& source);

/// Throws Error naming `source` unless `actions` and `mask` have the same shape with `columns` columns
/// and every observed entry is finite.
void checkImputeInput(const MatrixF& actions, const ActionMask& mask, Eigen::Index columns, const std::string& source);

/// checkImputeInput for the one row of Imputer::imputeRow, which also rejects mask entries other than
/// 0/1 (groupByMaskPattern's error in impute()). Allocates only to throw.
void checkImputeRow(const Eigen::Ref<const RowVectorF>& row, const Eigen::Ref<const RowMask>& observed,
                    Eigen::Index columns, const std::string& source);

}  // namespace corimp
