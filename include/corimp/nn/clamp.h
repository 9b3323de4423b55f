#pragma once
// Output bounds (e.g. the action range), with torch.clamp's gradient.

#include "corimp/nn/layer.h"

namespace corimp::nn {

/// \brief y = min(max(x, low), high); the gradient passes where low <= x <= high, as in PyTorch.
class Clamp : public Layer {
 public:
  /// Throws Error if low > high.
  Clamp(float low, float high);

  float low() const { return low_; }
  float high() const { return high_; }
  std::string describe() const override;
  Eigen::Index outputDim(Eigen::Index inputDim) const override { return inputDim; }
  void forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) override;
  void backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput, MatrixRef* gradInput,
                bool parameterGradients) override;

 private:
  float low_;
  float high_;
};

}  // namespace corimp::nn
