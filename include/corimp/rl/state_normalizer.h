#pragma once
// TD3_BC's state normalisation, (s - mean) / std with the dataset's statistics, kept with the policy
// so that evaluation and dataset collection feed the actor what it was trained on.

#include <string>

#include "corimp/data/matrix.h"
#include "corimp/data/model_file.h"

namespace corimp {

/// \brief Per-dimension mean and std of the training states; empty = identity.
struct StateNormalizer {
  RowVectorF mean;
  RowVectorF std;

  /// mean and std (ddof 0) of the rows of `states`, plus `epsilon` on std (TD3_BC: 1e-3).
  static StateNormalizer fit(const MatrixF& states, float epsilon = 1e-3f);

  bool empty() const { return mean.size() == 0; }
  /// normalises every row of `states` in place
  void apply(Eigen::Ref<MatrixF> states) const;
  /// out = normalised `state` (out is resized once)
  void apply(const VectorF& state, VectorF& out) const;

  /// arrays "state_mean" and "state_std" (1 x S); nothing when empty
  void save(ModelState& state) const;
  /// reads them if present, else returns an empty normaliser
  static StateNormalizer load(const ModelState& state);
};

}  // namespace corimp
