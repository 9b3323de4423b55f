#include "action_mask_rules.h"

#include <cmath>

#include "corimp/data/error.h"

namespace corimp {

namespace {

ActionMask maskFromValues(const MatrixF& actions, MissingAs missing_as) {
  ActionMask mask = ActionMask::Ones(actions.rows(), actions.cols());
  if (missing_as == MissingAs::None) return mask;
  for (Eigen::Index i = 0; i < actions.rows(); ++i)
    for (Eigen::Index j = 0; j < actions.cols(); ++j) {
      const float value = actions(i, j);
      if (missing_as == MissingAs::Nan ? std::isnan(value) : value == 0.0f) mask(i, j) = 0;
    }
  return mask;
}

}  // namespace

void settleActionMask(Transitions& data, bool had_mask, MissingAs missing_as, const std::string& path) {
  if (had_mask) {
    const bool same_shape =
        data.action_mask.rows() == data.actions.rows() && data.action_mask.cols() == data.actions.cols();
    if (same_shape && !holdsImputedValues(data.metadata))
      data.actions = (data.action_mask.array() == 0).select(0.0f, data.actions);
    return;
  }
  data.action_mask = maskFromValues(data.actions, missing_as);
  if (missing_as == MissingAs::Nan) data.actions = (data.action_mask.array() == 0).select(0.0f, data.actions);
  if (missing_as == MissingAs::None && data.actions.hasNaN())
    throw Error(path +
                ": 'actions' holds NaN and the file has no 'action_mask'; if NaN marks missing entries, "
                "read it with --missing-as nan");
}

}  // namespace corimp
