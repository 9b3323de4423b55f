#pragma once
// The building block of Mlp: a batch transform with its backward pass, on row-major batches.

#include <string>
#include <vector>

#include "corimp/data/matrix.h"
#include "corimp/nn/parameter.h"

namespace corimp::nn {

using MatrixRef = Eigen::Ref<MatrixF>;
using ConstMatrixRef = Eigen::Ref<const MatrixF>;

/// \brief Whether a forward pass trains (dropout active) or evaluates.
enum class Mode { Train, Eval };

/// \brief One stage of a network; input and output hold one row per sample.
///
/// Layers keep no copies of their inputs: the caller hands the forward input and output back to
/// backward(), so a network owns every activation buffer and sizes them once.
class Layer {
 public:
  virtual ~Layer() = default;

  /// Short description, e.g. "Linear(4, 1024)+ReLU".
  virtual std::string describe() const = 0;

  /// Output width for an input of `inputDim` columns.
  virtual Eigen::Index outputDim(Eigen::Index inputDim) const = 0;

  /// output = layer(input); output is pre-sized by the caller.
  virtual void forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) = 0;

  /// Given dLoss/dOutput, sets the parameter gradients (if `parameterGradients`) and writes
  /// dLoss/dInput into `*gradInput` (if non-null). `gradOutput` may be overwritten as scratch.
  virtual void backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput,
                        MatrixRef* gradInput, bool parameterGradients) = 0;

  /// Trainable parameters, in a fixed order; empty for parameter-free layers.
  virtual std::vector<Parameter*> parameters() { return {}; }
};

}  // namespace corimp::nn
