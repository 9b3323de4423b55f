#pragma once
// The paper's KNN baseline: scikit-learn's KNNImputer, same answers, with KD-tree searches per pair of
// mask patterns instead of a dense receivers x donors distance matrix.

#include <memory>
#include <vector>

#include "corimp/impute/imputer.h"
#include "corimp/impute/mask_patterns.h"

namespace corimp {

class KnnRowSearch;

/// \brief KNNImputer(n_neighbors=k, weights='uniform', metric='nan_euclidean') of scikit-learn.
///
/// For each row with missing entries and each of its missing columns c, the donors are the fit rows
/// observing c; the distance to a donor uses the coordinates present in both rows,
/// sqrt(p / n_present * sum (x_j - y_j)^2); the value is the mean of c over the k nearest donors, or the
/// fit mean of c when no donor shares a coordinate. Donors without a shared coordinate (NaN distance)
/// never count, as in scikit-learn since its 2024 fix (#29135); 1.2 still averaged them in when fewer
/// than k finite-distance donors existed.
///
/// Within one pair (receiver pattern, donor pattern) the shared coordinates and the p / n_present
/// factor are fixed, so each pair is one exact Euclidean k-nearest search (nanoflann KD-tree, or a
/// scan when there are few receivers); per-pair candidates are merged across the donor patterns that
/// observe c. Distances are double. Exact ties at the k-th distance are broken by the lower fit-row
/// index across patterns and arbitrarily inside one KD-tree — scikit-learn's argpartition is arbitrary
/// too, so results can differ only when tied donors differ in c.
///
/// As in scikit-learn the model is the fit data itself: save() stores every fit row and its mask, so
/// the model file grows with the dataset (4 * (p + p) bytes per row as float arrays).
///
/// imputeRow searches one KD-tree per donor pattern, built at its first call (see KnnRowSearch): the
/// same values as impute() without building a search per row. Not thread-safe (shared scratch).
class KnnImputer : public Imputer {
 public:
  explicit KnnImputer(int neighbors = 5);
  ~KnnImputer() override;

  std::string name() const override { return "knn"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;

  void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                 const Eigen::Ref<const RowVectorF>& context) const override;
  bool realTimeRow() const override { return true; }

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const FitProgress&) override;
  /// Validates and adopts fit data (shared by fit and load).
  void setFitData(MatrixF actions, ActionMask mask, const std::string& source);

  int neighbors_;
  MatrixF fitActions_;
  ActionMask fitMask_;
  VectorD columnMeans_;                              ///< fallback when no donor shares a coordinate
  std::vector<MaskPattern> fitPatterns_;             ///< donor rows grouped by pattern
  mutable std::unique_ptr<KnnRowSearch> rowSearch_;  ///< imputeRow's trees, built at its first call
};

}  // namespace corimp
