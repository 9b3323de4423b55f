#include "corimp/impute/time_neighbours.h"

namespace corimp {

ColumnNeighbours columnNeighbours(const ActionMask& mask, Eigen::Index column, const Episodes& episodes) {
  const Eigen::Index rows = mask.rows();
  ColumnNeighbours out;
  out.previous.assign(static_cast<std::size_t>(rows), -1);
  out.next.assign(static_cast<std::size_t>(rows), -1);
  for (const auto& [begin, end] : episodes.ranges(rows)) {
    Eigen::Index last = -1;
    for (Eigen::Index i = begin; i < end; ++i) {
      out.previous[static_cast<std::size_t>(i)] = last;
      if (mask(i, column)) last = i;
    }
    last = -1;
    for (Eigen::Index i = end - 1; i >= begin; --i) {
      out.next[static_cast<std::size_t>(i)] = last;
      if (mask(i, column)) last = i;
    }
  }
  return out;
}

float interpolateAt(const Eigen::Ref<const VectorF>& values, Eigen::Index row, Eigen::Index previous, Eigen::Index next,
                    float fallback) {
  if (previous < 0 && next < 0) return fallback;
  if (previous < 0) return values[next];
  if (next < 0) return values[previous];
  const double w = static_cast<double>(row - previous) / static_cast<double>(next - previous);
  return static_cast<float>((1.0 - w) * values[previous] + w * values[next]);
}

}  // namespace corimp
