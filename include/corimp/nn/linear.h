#pragma once
// Fully connected layer y = act(x W^T + b), the GEMM-carrying stage of every network.

#include <optional>
#include <random>

#include "corimp/nn/activation.h"
#include "corimp/nn/dropout.h"

namespace corimp::nn {

/// \brief Affine layer with PyTorch's default init and an optional fused output activation.
///
/// weight is out x in (PyTorch's layout), bias is 1 x out. The GEMMs go to nn/sgemm; the bias add,
/// the activation and a fused dropout are one element-wise pass, and so are their derivatives with the
/// bias gradient in backward.
class Linear : public Layer {
 public:
  /// Weight and bias drawn from U(-1/sqrt(in), 1/sqrt(in)) like torch.nn.Linear.
  Linear(Eigen::Index inputDim, Eigen::Index outputDim, std::mt19937_64& rng);

  /// Applies `activation` to the output from now on (Mlp calls this to fuse a following ReLU/Tanh).
  void fuseActivation(Activation activation) { activation_ = activation; }
  Activation activation() const { return activation_; }
  /// Applies inverted dropout after the ReLU from now on (Mlp calls this for a dropout directly after
  /// a Linear+ReLU). An output entry is then zero exactly when its gradient is, so backward needs no
  /// mask: d output / d pre-activation is 1/(1-p) where the output is positive and 0 elsewhere.
  /// Throws Error unless the activation is ReLU and 0 <= probability < 1.
  void fuseDropout(float probability, std::uint64_t seed);
  bool hasDropout() const { return dropout_.has_value(); }

  Parameter& weight() { return weight_; }
  Parameter& bias() { return bias_; }
  const Parameter& weight() const { return weight_; }
  const Parameter& bias() const { return bias_; }

  std::string describe() const override;
  Eigen::Index outputDim(Eigen::Index inputDim) const override;
  void forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) override;
  void backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput, MatrixRef* gradInput,
                bool parameterGradients) override;
  std::vector<Parameter*> parameters() override { return {&weight_, &bias_}; }

 private:
  Parameter weight_;
  Parameter bias_;
  Activation activation_ = Activation::Identity;
  std::optional<DropoutMask> dropout_;
  float lastKeepScale_ = 1.0f;  ///< 1/(1-p) if the last forward dropped entries, else 1
};

}  // namespace corimp::nn
