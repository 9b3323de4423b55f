#pragma once
// Element-wise non-linearities, usable fused into Linear or as a layer of their own.

#include "corimp/nn/layer.h"

namespace corimp::nn {

/// \brief The element-wise functions a layer can apply to its output.
enum class Activation { Identity, Relu, Tanh };

/// "ReLU", "Tanh" or "" for Identity.
std::string activationName(Activation activation);

/// output = f(input), element-wise.
void activate(Activation activation, const ConstMatrixRef& input, MatrixRef output);

/// values = f(values + bias) in one pass; `bias` is 1 x cols, added to every row.
void addBiasAndActivate(Activation activation, const ConstMatrixRef& bias, MatrixRef values);

/// grad *= f'(x), with f' written in terms of the output y = f(x) (both ReLU and Tanh allow it).
void multiplyByActivationDerivative(Activation activation, const ConstMatrixRef& output, MatrixRef grad);

/// \brief A stand-alone activation layer (Mlp fuses one that directly follows a Linear into it).
class ActivationLayer : public Layer {
 public:
  explicit ActivationLayer(Activation activation) : activation_(activation) {}

  Activation activation() const { return activation_; }
  std::string describe() const override { return activationName(activation_); }
  Eigen::Index outputDim(Eigen::Index inputDim) const override { return inputDim; }
  void forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) override;
  void backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput, MatrixRef* gradInput,
                bool parameterGradients) override;

 private:
  Activation activation_;
};

}  // namespace corimp::nn
