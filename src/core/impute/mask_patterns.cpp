#include "corimp/impute/mask_patterns.h"

#include <cmath>
#include <unordered_map>

#include "corimp/data/error.h"

namespace corimp {

std::vector<MaskPattern> groupByMaskPattern(const ActionMask& mask, const std::string& source) {
  if (mask.cols() > 64) {
    throw Error(source + ": mask has " + std::to_string(mask.cols()) + " columns, at most 64 supported");
  }
  std::vector<MaskPattern> patterns;
  std::unordered_map<std::uint64_t, std::size_t> index_of;
  for (Eigen::Index r = 0; r < mask.rows(); ++r) {
    std::uint64_t observed = 0;
    for (Eigen::Index c = 0; c < mask.cols(); ++c) {
      const std::uint8_t bit = mask(r, c);
      if (bit > 1) {
        throw Error(source + ": mask entry (" + std::to_string(r) + ", " + std::to_string(c) + ") is " +
                    std::to_string(bit) + ", expected 0 or 1");
      }
      observed |= std::uint64_t{bit} << c;
    }
    const auto [it, inserted] = index_of.emplace(observed, patterns.size());
    if (inserted) patterns.push_back(MaskPattern{observed, {}});
    patterns[it->second].rows.push_back(r);
  }
  return patterns;
}

void checkImputeInput(const MatrixF& actions, const ActionMask& mask, Eigen::Index columns, const std::string& source) {
  if (actions.rows() != mask.rows() || actions.cols() != mask.cols()) {
    throw Error(source + ": actions are " + std::to_string(actions.rows()) + "x" + std::to_string(actions.cols()) +
                " but the mask is " + std::to_string(mask.rows()) + "x" + std::to_string(mask.cols()));
  }
  if (actions.cols() != columns) {
    throw Error(source + ": actions have " + std::to_string(actions.cols()) + " columns, the fitted model " +
                std::to_string(columns));
  }
  for (Eigen::Index r = 0; r < actions.rows(); ++r) {
    for (Eigen::Index c = 0; c < actions.cols(); ++c) {
      if (mask(r, c) && !std::isfinite(actions(r, c))) {
        throw Error(source + ": observed action (" + std::to_string(r) + ", " + std::to_string(c) + ") is not finite");
      }
    }
  }
}

void checkImputeRow(const Eigen::Ref<const RowVectorF>& row, const Eigen::Ref<const RowMask>& observed,
                    Eigen::Index columns, const std::string& source) {
  if (row.size() != columns || observed.size() != columns) {
    throw Error(source + ": a row of " + std::to_string(row.size()) + " actions (mask " +
                std::to_string(observed.size()) + "), the fitted model has " + std::to_string(columns));
  }
  for (Eigen::Index c = 0; c < columns; ++c) {
    if (observed[c] > 1) throw Error(source + ": mask entry " + std::to_string(c) + " is neither 0 nor 1");
    if (observed[c] && !std::isfinite(row[c])) {
      throw Error(source + ": observed action " + std::to_string(c) + " is not finite");
    }
  }
}

}  // namespace corimp
