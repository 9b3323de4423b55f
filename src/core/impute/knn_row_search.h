#pragma once
// Private to impute/: KnnImputer's search for one row at a time, built once so that a live node's tick
// neither allocates nor scans the donors.

#include <cstdint>
#include <memory>
#include <vector>

#include "corimp/impute/mask_patterns.h"
#include "knn_candidates.h"

namespace corimp {

class MaskedDonorTree;

/// \brief One KD-tree per donor pattern over all the columns its rows observe, searched in whichever
/// of those columns a query row shares with it.
///
/// impute() groups receivers by pattern and builds trees over exactly the shared columns, which pays
/// off over many rows; a single row cannot wait for that, and one tree per (receiver, donor) pattern
/// pair would multiply the model's memory by up to 2^p. Here a query's unshared columns contribute
/// nothing to the distance or to the tree's pruning bounds, so the search stays exact (same candidates
/// as impute's, ties aside); its cost grows as fewer columns are shared, up to a scan of the donors
/// when the row shares a single coordinate with them.
class KnnRowSearch {
 public:
  /// Indexes the rows of each of `patterns` (the fit data's, grouped) for k-nearest searches.
  KnnRowSearch(const MatrixF& fit_actions, const std::vector<MaskPattern>& patterns, int neighbors);
  ~KnnRowSearch();
  KnnRowSearch(const KnnRowSearch&) = delete;
  KnnRowSearch& operator=(const KnnRowSearch&) = delete;

  /// \name Real-Time Safe Functions
  ///@{
  /// Fills the columns of `row` (full width) missing from `observed` (bit c = column c observed), as
  /// KnnImputer::impute does; `fit_actions` and `column_means` are the ones given to the constructor.
  void impute(float* row, std::uint64_t observed, const MatrixF& fit_actions, const VectorD& column_means);
  ///@}

 private:
  int neighbors_;
  std::vector<std::unique_ptr<MaskedDonorTree>> trees_;  ///< one per fit pattern
  std::vector<KnnCandidate> candidates_, donors_;        ///< scratch with capacity trees x k
};

}  // namespace corimp
