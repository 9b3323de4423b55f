#pragma once
// A trainable tensor and its gradient, the unit optimisers and weight files work on.

#include <string>

#include "corimp/data/matrix.h"

namespace corimp::nn {

/// \brief A named weight matrix with its gradient of the same shape.
struct Parameter {
  std::string name;  ///< role inside its layer: "weight" or "bias"
  MatrixF value;
  MatrixF grad;  ///< overwritten (not accumulated) by every backward pass that computes it
};

}  // namespace corimp::nn
