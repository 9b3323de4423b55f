#pragma once
// A missing entry's neighbours in time: the nearest rows before and after it, in its episode, where
// its channel was observed. What hold-last and interpolation fill from, and what corimp_seq reads.

#include <vector>

#include "corimp/data/matrix.h"
#include "corimp/impute/episodes.h"

namespace corimp {

/// \brief For each row, the nearest row of the same episode before / after it where one column is
/// observed (-1: none). Built in one pass per column.
struct ColumnNeighbours {
  std::vector<Eigen::Index> previous, next;
};

/// The neighbours of every row in column `column` of `mask`, within the episodes of `episodes`.
ColumnNeighbours columnNeighbours(const ActionMask& mask, Eigen::Index column, const Episodes& episodes);

/// Linear interpolation in time of `values` (a column) at row `row` between rows `previous` and `next`
/// (either -1: the other one's value is held); `fallback` when both are -1.
float interpolateAt(const Eigen::Ref<const VectorF>& values, Eigen::Index row, Eigen::Index previous, Eigen::Index next,
                    float fallback);

}  // namespace corimp
