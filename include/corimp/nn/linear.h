#pragma once
// Fully connected layer y = act(x W^T + b), the GEMM-carrying stage of every network.

#include <random>

#include "corimp/nn/activation.h"

namespace corimp::nn {

/// \brief Affine layer with PyTorch's default init and an optional fused output activation.
///
/// weight is out x in (PyTorch's layout), bias is 1 x out. The GEMMs go to OpenBLAS; the bias add
/// and the activation (and its derivative in backward) are one element-wise pass each.
class Linear : public Layer {
 public:
  /// Weight and bias drawn from U(-1/sqrt(in), 1/sqrt(in)) like torch.nn.Linear.
  Linear(Eigen::Index inputDim, Eigen::Index outputDim, std::mt19937_64& rng);

  /// Applies `activation` to the output from now on (Mlp calls this to fuse a following ReLU/Tanh).
  void fuseActivation(Activation activation) { activation_ = activation; }
  Activation activation() const { return activation_; }

  Parameter& weight() { return weight_; }
  Parameter& bias() { return bias_; }
  const Parameter& weight() const { return weight_; }
  const Parameter& bias() const { return bias_; }

  std::string describe() const override;
  Eigen::Index outputDim(Eigen::Index inputDim) const override;
  void forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) override;
  void backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput,
                MatrixRef* gradInput, bool parameterGradients) override;
  std::vector<Parameter*> parameters() override { return {&weight_, &bias_}; }

 private:
  Parameter weight_;
  Parameter bias_;
  Activation activation_ = Activation::Identity;
};

}  // namespace corimp::nn
