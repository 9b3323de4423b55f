#include "corimp/impute/mask_checks.h"

#include "corimp/data/error.h"

namespace corimp {

static std::string shapeText(Eigen::Index rows, Eigen::Index cols) {
  return "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

void requireMaskShape(const std::string& method, const MatrixF& actions, const ActionMask& mask) {
  if (mask.rows() != actions.rows() || mask.cols() != actions.cols())
    throw Error(method + ": mask has shape " + shapeText(mask.rows(), mask.cols()) + ", actions have " +
                shapeText(actions.rows(), actions.cols()));
}

void requireActionDim(const std::string& method, const MatrixF& actions, Eigen::Index expected) {
  if (actions.cols() != expected)
    throw Error(method + ": actions have " + std::to_string(actions.cols()) + " dims, the model was fitted on " +
                std::to_string(expected));
}

}  // namespace corimp
