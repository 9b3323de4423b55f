#pragma once
// Private to impute/: how KnnImputer turns the nearest donors found for one row into its values, shared
// by the batch search (impute) and the real-time one (imputeRow) so both give the same answer.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "corimp/data/matrix.h"

namespace corimp {

/// A donor found for one receiver row: scaled squared nan_euclidean distance, fit row, donor group.
struct KnnCandidate {
  double distance;
  Eigen::Index row;
  int group;
};

/// Nearer first; ties by the lower fit row, so the order does not depend on the search structure.
inline bool closer(const KnnCandidate& a, const KnnCandidate& b) {
  return a.distance < b.distance || (a.distance == b.distance && a.row < b.row);
}

/// Writes into `out` (one row, full width) each column of `missing`: the mean of that column over the
/// k nearest `candidates` from groups that observe it (`groupObserves(group, column)`), or its fit
/// mean if there is none. `donors` is scratch; nothing allocates once its capacity holds the candidates.
template <class GroupObserves>
void fillFromCandidates(std::uint64_t missing, int k, const std::vector<KnnCandidate>& candidates,
                        GroupObserves groupObserves, const MatrixF& fit_actions, const VectorD& column_means,
                        std::vector<KnnCandidate>& donors, float* out) {
  for (Eigen::Index c = 0; c < fit_actions.cols(); ++c) {
    if (!((missing >> c) & 1u)) continue;
    donors.clear();
    for (const KnnCandidate& candidate : candidates) {
      if (groupObserves(candidate.group, c)) donors.push_back(candidate);
    }
    if (donors.empty()) {
      out[c] = static_cast<float>(column_means[c]);
      continue;
    }
    const std::size_t kept = std::min<std::size_t>(static_cast<std::size_t>(k), donors.size());
    std::partial_sort(donors.begin(), donors.begin() + static_cast<std::ptrdiff_t>(kept), donors.end(), closer);
    double sum = 0.0;
    for (std::size_t j = 0; j < kept; ++j) sum += fit_actions(donors[j].row, c);
    out[c] = static_cast<float>(sum / static_cast<double>(kept));
  }
}

}  // namespace corimp
