#include "knn_row_search.h"

#include <algorithm>
#include <nanoflann.hpp>

namespace corimp {
namespace {

/// nanoflann's L2_Simple_Adaptor, except that the dimensions the data source marks inactive for the
/// current query add nothing, neither to a distance nor to a bound (so pruning on them never happens).
template <class DataSource>
struct MaskedL2 {
  using ElementType = double;
  using DistanceType = double;

  const DataSource& data_source;

  explicit MaskedL2(const DataSource& source) : data_source(source) {}

  // Same additions in the same (ascending column) order as impute's search over the shared columns.
  double evalMetric(const double* a, std::uint32_t b, std::size_t size) const {
    double result = 0.0;
    for (std::size_t d = 0; d < size; ++d) {
      if (!data_source.active(d)) continue;
      const double diff = a[d] - data_source.kdtree_get_pt(b, d);
      result += diff * diff;
    }
    return result;
  }

  template <typename U, typename V>
  double accum_dist(const U a, const V b, std::size_t d) const {
    return data_source.active(d) ? (a - b) * (a - b) : 0.0;
  }
};

}  // namespace

/// \brief The fit rows of one donor pattern over the columns they observe, in a KD-tree searched in a
/// per-query subset of those columns. Also the tree's nanoflann dataset, hence not movable.
class MaskedDonorTree {
 public:
  MaskedDonorTree(const MatrixF& fit_actions, const MaskPattern& donors)
      : observed_(donors.observed), rows_(donors.rows), columnCount_(fit_actions.cols()) {
    for (Eigen::Index c = 0; c < fit_actions.cols(); ++c) {
      if (donors.observes(c)) columns_.push_back(c);
    }
    const std::size_t dims = columns_.size();
    points_.resize(rows_.size() * dims);
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      for (std::size_t d = 0; d < dims; ++d) points_[i * dims + d] = fit_actions(rows_[i], columns_[d]);
    }
    active_.assign(dims, 1);
    bounds_.assign(dims, 0.0);
    tree_ = std::make_unique<Tree>(static_cast<int>(dims), *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  MaskedDonorTree(const MaskedDonorTree&) = delete;
  MaskedDonorTree& operator=(const MaskedDonorTree&) = delete;

  std::uint64_t observed() const { return observed_; }
  bool observes(Eigen::Index column) const { return (observed_ >> column) & 1u; }

  /// Appends the `k` donors nearest to `receiver` (full width) over the columns of `shared` (a non-empty
  /// subset of observed()) to `out`. Allocates nothing if `out` has the capacity.
  void nearest(const float* receiver, std::uint64_t shared, int k, int group, std::vector<KnnCandidate>& out) {
    double query[64];
    int sharedCount = 0;
    for (std::size_t d = 0; d < columns_.size(); ++d) {
      active_[d] = (shared >> columns_[d]) & 1u;
      query[d] = active_[d] ? receiver[columns_[d]] : 0.0;
      sharedCount += active_[d];
    }
    const std::size_t wanted = std::min<std::size_t>(static_cast<std::size_t>(k), rows_.size());
    std::uint32_t foundIndex[64];
    double foundDistance[64];
    nanoflann::KNNResultSet<double, std::uint32_t, std::size_t> result(wanted);
    result.init(foundIndex, foundDistance);
    // findNeighbors would allocate its per-dimension bounds on every call; these are kept.
    std::fill(bounds_.begin(), bounds_.end(), 0.0);
    const double initial = tree_->computeInitialDistances(*tree_, query, bounds_);
    tree_->searchLevel(result, query, tree_->root_node, initial, bounds_, 1.0f);
    // nan_euclidean's p / n_present, as in impute
    const double scale = static_cast<double>(columnCount_) / static_cast<double>(sharedCount);
    for (std::size_t j = 0; j < result.size(); ++j) {
      out.push_back(KnnCandidate{scale * foundDistance[j], rows_[foundIndex[j]], group});
    }
  }

  // nanoflann dataset adaptor interface
  std::size_t kdtree_get_point_count() const { return rows_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points_[i * columns_.size() + d]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
  bool active(std::size_t d) const { return active_[d] != 0; }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<MaskedL2<MaskedDonorTree>, MaskedDonorTree, -1, std::uint32_t>;
  std::uint64_t observed_;
  std::vector<Eigen::Index> rows_;     ///< fit row of each point
  Eigen::Index columnCount_;           ///< p, all action columns
  std::vector<Eigen::Index> columns_;  ///< the observed columns, ascending: the tree's dimensions
  std::vector<float> points_;          ///< rows_ x columns_, as in the fit data (read as double)
  std::vector<std::uint8_t> active_;   ///< per dimension: shared with the current query
  Tree::distance_vector_t bounds_;     ///< the search's per-dimension bounds, reused
  std::unique_ptr<Tree> tree_;
};

KnnRowSearch::KnnRowSearch(const MatrixF& fit_actions, const std::vector<MaskPattern>& patterns, int neighbors)
    : neighbors_(neighbors) {
  for (const MaskPattern& pattern : patterns) {
    if (pattern.observed != 0) trees_.push_back(std::make_unique<MaskedDonorTree>(fit_actions, pattern));
  }
  candidates_.reserve(trees_.size() * static_cast<std::size_t>(neighbors));
  donors_.reserve(candidates_.capacity());
}

KnnRowSearch::~KnnRowSearch() = default;

void KnnRowSearch::impute(float* row, std::uint64_t observed, const MatrixF& fit_actions, const VectorD& column_means) {
  const Eigen::Index p = fit_actions.cols();
  const std::uint64_t allColumns = p == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << p) - 1;
  const std::uint64_t missing = allColumns & ~observed;
  if (missing == 0) return;
  candidates_.clear();
  // As impute: donor patterns that observe a missing column and share a coordinate (else NaN distance).
  for (std::size_t g = 0; g < trees_.size(); ++g) {
    MaskedDonorTree& tree = *trees_[g];
    const std::uint64_t shared = tree.observed() & observed;
    if ((tree.observed() & missing) == 0 || shared == 0) continue;
    tree.nearest(row, shared, neighbors_, static_cast<int>(g), candidates_);
  }
  const auto observes = [this](int group, Eigen::Index c) { return trees_[group]->observes(c); };
  fillFromCandidates(missing, neighbors_, candidates_, observes, fit_actions, column_means, donors_, row);
}

}  // namespace corimp
