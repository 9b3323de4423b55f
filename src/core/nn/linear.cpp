#include "corimp/nn/linear.h"

#include <cmath>

#include "blas.h"
#include "corimp/data/error.h"

namespace corimp::nn {

Linear::Linear(Eigen::Index inputDim, Eigen::Index outputDim, std::mt19937_64& rng) {
  if (inputDim < 1 || outputDim < 1) {
    throw Error("Linear: dims must be positive, got " + std::to_string(inputDim) + " -> " +
                std::to_string(outputDim));
  }
  // torch.nn.Linear.reset_parameters: kaiming_uniform(a = sqrt(5)) gives the same bound as the bias.
  const float bound = 1.0f / std::sqrt(static_cast<float>(inputDim));
  std::uniform_real_distribution<float> uniform(-bound, bound);
  weight_ = {"weight", MatrixF(outputDim, inputDim), MatrixF::Zero(outputDim, inputDim)};
  bias_ = {"bias", MatrixF(1, outputDim), MatrixF::Zero(1, outputDim)};
  for (Eigen::Index i = 0; i < weight_.value.size(); ++i) weight_.value.data()[i] = uniform(rng);
  for (Eigen::Index i = 0; i < bias_.value.size(); ++i) bias_.value.data()[i] = uniform(rng);
}

std::string Linear::describe() const {
  const std::string suffix = activationName(activation_);
  return "Linear(" + std::to_string(weight_.value.cols()) + ", " + std::to_string(weight_.value.rows()) + ")" +
         (suffix.empty() ? "" : "+" + suffix);
}

Eigen::Index Linear::outputDim(Eigen::Index inputDim) const {
  if (inputDim != weight_.value.cols()) {
    throw Error("Linear: input has " + std::to_string(inputDim) + " columns, layer expects " +
                std::to_string(weight_.value.cols()));
  }
  return weight_.value.rows();
}

void Linear::forward(const ConstMatrixRef& input, MatrixRef output, Mode) {
  gemm(input, false, weight_.value, true, output);
  addBiasAndActivate(activation_, bias_.value, output);
}

void Linear::backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput,
                      MatrixRef* gradInput, bool parameterGradients) {
  // gradOutput becomes dLoss/d(pre-activation) in place.
  multiplyByActivationDerivative(activation_, output, gradOutput);
  if (parameterGradients) {
    gemm(gradOutput, true, input, false, weight_.grad);
    bias_.grad = gradOutput.colwise().sum();
  }
  if (gradInput != nullptr) gemm(gradOutput, false, weight_.value, false, *gradInput);
}

}  // namespace corimp::nn
