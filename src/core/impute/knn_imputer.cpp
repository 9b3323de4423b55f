#include "corimp/impute/knn_imputer.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <nanoflann.hpp>

#include "corimp/data/error.h"
#include "knn_candidates.h"
#include "knn_row_search.h"

namespace corimp {
namespace {

using Index = Eigen::Index;

/// \brief The fit rows of one donor pattern, restricted to the coordinates they share with one
/// receiver pattern, searchable for the nearest rows to a receiver.
///
/// Also the nanoflann dataset adaptor of its own KD-tree, hence neither copyable nor movable.
class DonorGroup {
 public:
  DonorGroup(const MatrixF& fit_actions, const MaskPattern& donors, std::uint64_t shared, Index receivers)
      : observed_(donors.observed), rows_(donors.rows) {
    for (Index c = 0; c < fit_actions.cols(); ++c) {
      if ((shared >> c) & 1u) sharedColumns_.push_back(c);
    }
    scale_ = static_cast<double>(fit_actions.cols()) / static_cast<double>(sharedColumns_.size());
    const std::size_t dims = sharedColumns_.size();
    points_.resize(rows_.size() * dims);
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      for (std::size_t d = 0; d < dims; ++d) points_[i * dims + d] = fit_actions(rows_[i], sharedColumns_[d]);
    }
    // A tree costs about log2(n) point visits per donor to build; scanning costs one per receiver.
    const double tree_worth = 4.0 * std::log2(static_cast<double>(rows_.size()) + 2.0);
    if (static_cast<double>(receivers) > tree_worth) {
      tree_ = std::make_unique<Tree>(static_cast<int>(dims), *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    }
  }
  DonorGroup(const DonorGroup&) = delete;
  DonorGroup& operator=(const DonorGroup&) = delete;

  bool observes(Index column) const { return (observed_ >> column) & 1u; }

  /// Appends this group's `k` nearest donors to the receiver row `receiver` (full width) to `out`.
  void nearest(const float* receiver, int k, int group, std::vector<KnnCandidate>& out) const {
    const std::size_t dims = sharedColumns_.size();
    double query[64];
    for (std::size_t d = 0; d < dims; ++d) query[d] = receiver[sharedColumns_[d]];
    const std::size_t wanted = std::min<std::size_t>(static_cast<std::size_t>(k), rows_.size());
    std::uint32_t found_index[64];
    double found_distance[64];
    nanoflann::KNNResultSet<double, std::uint32_t, std::size_t> result(wanted);
    result.init(found_index, found_distance);
    if (tree_) {
      tree_->findNeighbors(result, query, nanoflann::SearchParams());
    } else {
      for (std::size_t i = 0; i < rows_.size(); ++i) {
        const double* point = &points_[i * dims];
        double squared = 0.0;
        for (std::size_t d = 0; d < dims; ++d) squared += (query[d] - point[d]) * (query[d] - point[d]);
        if (!result.full() || squared < result.worstDist()) result.addPoint(squared, static_cast<std::uint32_t>(i));
      }
    }
    for (std::size_t j = 0; j < result.size(); ++j) {
      out.push_back(KnnCandidate{scale_ * found_distance[j], rows_[found_index[j]], group});
    }
  }

  // nanoflann dataset adaptor interface
  std::size_t kdtree_get_point_count() const { return rows_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points_[i * sharedColumns_.size() + d]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, DonorGroup>, DonorGroup, -1,
                                                   std::uint32_t>;
  std::uint64_t observed_;
  const std::vector<Index>& rows_;
  std::vector<Index> sharedColumns_;
  double scale_ = 1.0;  ///< nan_euclidean's p / n_present, squared distances
  std::vector<double> points_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace

KnnImputer::KnnImputer(int neighbors) : neighbors_(neighbors) {
  if (neighbors < 1 || neighbors > 64) {
    throw Error("knn: neighbours must be in 1..64, got " + std::to_string(neighbors));
  }
}

KnnImputer::~KnnImputer() = default;

void KnnImputer::setFitData(MatrixF actions, ActionMask mask, const std::string& source) {
  checkImputeInput(actions, mask, actions.cols(), source);
  std::vector<MaskPattern> patterns = groupByMaskPattern(mask, source);
  VectorD means = VectorD::Zero(actions.cols());
  for (Index c = 0; c < actions.cols(); ++c) {
    Index observed = 0;
    for (Index r = 0; r < actions.rows(); ++r) {
      if (!mask(r, c)) continue;
      means[c] += actions(r, c);
      ++observed;
    }
    if (observed == 0) throw Error(source + ": action column " + std::to_string(c) + " has no observed value");
    means[c] /= static_cast<double>(observed);
  }
  fitActions_ = std::move(actions);
  fitMask_ = std::move(mask);
  columnMeans_ = means;
  fitPatterns_ = std::move(patterns);
  rowSearch_.reset();
}

void KnnImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF&, const FitProgress&) {
  setFitData(actions, mask, "knn fit");
}

MatrixF KnnImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& /*context*/) const {
  if (columnMeans_.size() == 0) throw Error("knn impute: the imputer is not fitted");
  const Index p = columnMeans_.size();
  checkImputeInput(actions, mask, p, "knn impute");
  const std::uint64_t all_columns = p == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << p) - 1;
  MatrixF imputed = actions;
  std::vector<KnnCandidate> candidates;
  std::vector<KnnCandidate> donors;
  for (const MaskPattern& receivers : groupByMaskPattern(mask, "knn impute")) {
    const std::uint64_t missing = all_columns & ~receivers.observed;
    if (missing == 0) continue;
    // Donor patterns that observe one of the missing columns and share a coordinate (else NaN distance).
    std::vector<std::unique_ptr<DonorGroup>> groups;
    for (const MaskPattern& donor_pattern : fitPatterns_) {
      const std::uint64_t shared = donor_pattern.observed & receivers.observed;
      if ((donor_pattern.observed & missing) == 0 || shared == 0) continue;
      groups.push_back(
          std::make_unique<DonorGroup>(fitActions_, donor_pattern, shared, static_cast<Index>(receivers.rows.size())));
    }
    for (const Index r : receivers.rows) {
      candidates.clear();
      for (std::size_t g = 0; g < groups.size(); ++g) {
        groups[g]->nearest(&actions(r, 0), neighbors_, static_cast<int>(g), candidates);
      }
      const auto observes = [&groups](int group, Index c) { return groups[group]->observes(c); };
      fillFromCandidates(missing, neighbors_, candidates, observes, fitActions_, columnMeans_, donors, &imputed(r, 0));
    }
  }
  return imputed;
}

void KnnImputer::imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                           const Eigen::Ref<const RowVectorF>& /*context*/) const {
  if (columnMeans_.size() == 0) throw Error("knn impute: the imputer is not fitted");
  checkImputeRow(row, observed, columnMeans_.size(), "knn impute");
  std::uint64_t bits = 0;
  for (Index c = 0; c < row.size(); ++c) bits |= std::uint64_t{observed[c]} << c;
  if (!rowSearch_) rowSearch_ = std::make_unique<KnnRowSearch>(fitActions_, fitPatterns_, neighbors_);
  rowSearch_->impute(row.data(), bits, fitActions_, columnMeans_);
}

ModelState KnnImputer::save() const {
  if (columnMeans_.size() == 0) throw Error("knn save: the imputer is not fitted");
  ModelState state;
  state.attributes["method"] = name();
  state.attributes["neighbors"] = std::to_string(neighbors_);
  state.arrays["fit_actions"] = fitActions_;
  state.arrays["fit_mask"] = fitMask_.cast<float>();
  return state;
}

void KnnImputer::load(const ModelState& state) {
  if (state.attribute("method") != name()) {
    throw Error("knn model: method is '" + state.attribute("method") + "', expected 'knn'");
  }
  const MatrixF& mask = state.array("fit_mask");
  if ((mask.array() != 0.0f && mask.array() != 1.0f).any()) {
    throw Error("knn model: array 'fit_mask' holds values other than 0 and 1");
  }
  int neighbors = 0;
  try {
    neighbors = std::stoi(state.attribute("neighbors"));
  } catch (const std::logic_error&) {
    throw Error("knn model: attribute 'neighbors' is not an integer");
  }
  const KnnImputer checked(neighbors);  // the range check of the constructor
  setFitData(state.array("fit_actions"), mask.cast<std::uint8_t>(), "knn model");
  neighbors_ = neighbors;
}

}  // namespace corimp
