#include "corimp/impute/time_baseline_imputer.h"

#include "corimp/data/error.h"
#include "corimp/impute/mask_checks.h"
#include "corimp/impute/mean_imputer.h"
#include "corimp/impute/time_neighbours.h"

namespace corimp {

void TimeBaselineImputer::learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                const FitProgress& progress) {
  MeanImputer mean;
  mean.fit(actions, mask, context, progress);
  means_ = mean.means();
}

MatrixF TimeBaselineImputer::impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const {
  return imputeEpisodes(actions, mask, context, Episodes{});
}

MatrixF TimeBaselineImputer::imputeEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF&,
                                            const Episodes& episodes) const {
  if (means_.size() == 0) throw Error(name() + ": the imputer is not fitted (call fit or load first)");
  requireMaskShape(name(), actions, mask);
  requireActionDim(name(), actions, means_.size());
  MatrixF out = actions;
  for (Eigen::Index j = 0; j < actions.cols(); ++j) {
    const ColumnNeighbours around = columnNeighbours(mask, j, episodes);
    const VectorF column = actions.col(j);
    for (Eigen::Index i = 0; i < actions.rows(); ++i) {
      if (mask(i, j)) continue;
      const Eigen::Index previous = around.previous[static_cast<std::size_t>(i)];
      const Eigen::Index next = around.next[static_cast<std::size_t>(i)];
      // hold_last looks ahead only where nothing came before (a gap at the episode's start)
      out(i, j) = interpolateAt(column, i, previous, kind_ == Kind::HoldLast && previous >= 0 ? -1 : next, means_[j]);
    }
  }
  return out;
}

void TimeBaselineImputer::imputeInWindow(Eigen::Ref<MatrixF> actions, const Eigen::Ref<const ActionMask>& mask,
                                         const Eigen::Ref<const MatrixF>&, Eigen::Index row) const {
  if (means_.size() == 0) throw Error(name() + ": the imputer is not fitted (call fit or load first)");
  if (windowRows() == 0) throw Error(name() + " needs the next observed value: it has no live path");
  if (actions.cols() != means_.size() || mask.cols() != means_.size() || row < 0 || row >= actions.rows())
    throw Error(name() + ": a window of " + std::to_string(actions.cols()) + " dims, the model was fitted on " +
                std::to_string(means_.size()));
  for (Eigen::Index j = 0; j < actions.cols(); ++j) {
    if (mask(row, j)) continue;
    Eigen::Index last = row - 1;
    while (last >= 0 && !mask(last, j)) --last;
    actions(row, j) = last >= 0 ? actions(last, j) : means_[j];
  }
}

ModelState TimeBaselineImputer::save() const { return ModelState{{{"means", MatrixF(means_)}}, {{"method", name()}}}; }

void TimeBaselineImputer::load(const ModelState& state) {
  const MatrixF& means = state.array("means");
  if (means.rows() != 1) throw Error(name() + ": model array 'means' must be a single row");
  means_ = means.row(0);
}

}  // namespace corimp
