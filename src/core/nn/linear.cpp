#include "corimp/nn/linear.h"

#include <algorithm>
#include <cmath>

#include "blas.h"
#include "corimp/data/error.h"
#include "kernels/kernels.h"
#include "parallel.h"

namespace corimp::nn {
namespace {

// values = max(values + bias, 0) * keep for rows [begin, end), keep drawn from `mask` for the same
// entries the stand-alone Dropout layer would draw, a cache-resident chunk of a row at a time.
void addBiasReluAndDrop(const DropoutMask& mask, const float* bias, MatrixRef values, std::ptrdiff_t begin,
                        std::ptrdiff_t end) {
  constexpr std::ptrdiff_t kChunk = 256;
  alignas(64) float keep[kChunk];
  const std::ptrdiff_t cols = values.cols();
  const auto pass = kernels().addBiasReluKeep;
  for (std::ptrdiff_t r = begin; r < end; ++r) {
    float* row = values.data() + r * values.outerStride();
    for (std::ptrdiff_t c0 = 0; c0 < cols; c0 += kChunk) {
      const std::ptrdiff_t width = std::min(kChunk, cols - c0);
      mask.fill(static_cast<std::uint64_t>(r * cols + c0), width, keep);
      pass(row + c0, bias + c0, keep, width);
    }
  }
}

// values = f(values + bias) for rows [begin, end): the family's kernels for Identity and ReLU, Eigen's
// vectorised tanh for Tanh (only actors' small output layers use it).
void addBiasAndActivateRows(Activation activation, const MatrixF& bias, MatrixRef values, std::ptrdiff_t begin,
                            std::ptrdiff_t end) {
  if (activation == Activation::Tanh) {
    addBiasAndActivate(activation, bias, values.middleRows(begin, end - begin));
    return;
  }
  const auto pass = activation == Activation::Relu ? kernels().addBiasRelu : kernels().addBias;
  for (std::ptrdiff_t r = begin; r < end; ++r)
    pass(values.data() + r * values.outerStride(), bias.data(), values.cols());
}

// grad <- derivative(output, grad) for columns [begin, end), in place, and their column sums (the bias
// gradient, when asked) accumulated row after row: a fixed order, so any split over threads gives the
// same bits.
void backpropagateColumns(Activation activation, float keepScale, const ConstMatrixRef& output, MatrixRef grad,
                          std::ptrdiff_t begin, std::ptrdiff_t end, float* biasGrad) {
  const Kernels& family = kernels();
  float* biasSlice = biasGrad == nullptr ? nullptr : biasGrad + begin;
  for (std::ptrdiff_t r = 0; r < grad.rows(); ++r) {
    const float* y = output.data() + r * output.outerStride() + begin;
    float* g = grad.data() + r * grad.outerStride() + begin;
    switch (activation) {
      case Activation::Identity:  // gradOutput already is the pre-activation gradient
        if (biasSlice != nullptr) family.accumulate(g, end - begin, biasSlice);
        break;
      case Activation::Relu:  // with a fused dropout, a positive output is a kept one
        family.reluBackward(y, g, end - begin, keepScale, biasSlice);
        break;
      case Activation::Tanh:
        family.tanhBackward(y, g, end - begin, biasSlice);
        break;
    }
  }
}

}  // namespace

Linear::Linear(Eigen::Index inputDim, Eigen::Index outputDim, std::mt19937_64& rng) {
  if (inputDim < 1 || outputDim < 1) {
    throw Error("Linear: dims must be positive, got " + std::to_string(inputDim) + " -> " + std::to_string(outputDim));
  }
  // torch.nn.Linear.reset_parameters: kaiming_uniform(a = sqrt(5)) gives the same bound as the bias.
  const float bound = 1.0f / std::sqrt(static_cast<float>(inputDim));
  std::uniform_real_distribution<float> uniform(-bound, bound);
  weight_ = {"weight", MatrixF(outputDim, inputDim), MatrixF::Zero(outputDim, inputDim)};
  bias_ = {"bias", MatrixF(1, outputDim), MatrixF::Zero(1, outputDim)};
  for (Eigen::Index i = 0; i < weight_.value.size(); ++i) weight_.value.data()[i] = uniform(rng);
  for (Eigen::Index i = 0; i < bias_.value.size(); ++i) bias_.value.data()[i] = uniform(rng);
}

Eigen::Index Linear::outputDim(Eigen::Index inputDim) const {
  if (inputDim != weight_.value.cols()) {
    throw Error("Linear: input has " + std::to_string(inputDim) + " columns, layer expects " +
                std::to_string(weight_.value.cols()));
  }
  return weight_.value.rows();
}

void Linear::fuseDropout(float probability, std::uint64_t seed) {
  if (activation_ != Activation::Relu)
    throw Error("Linear::fuseDropout: needs a fused ReLU, the layer has " + describe());
  dropout_.emplace(probability, seed);
}

std::string Linear::describe() const {
  const std::string suffix = activationName(activation_);
  return "Linear(" + std::to_string(weight_.value.cols()) + ", " + std::to_string(weight_.value.rows()) + ")" +
         (suffix.empty() ? "" : "+" + suffix) + (dropout_ ? "+" + dropoutName(dropout_->probability()) : "");
}

void Linear::forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) {
  gemm(input, false, weight_.value, true, output);
  const bool drop = dropout_ && mode == Mode::Train && dropout_->probability() > 0.0f;
  lastKeepScale_ = drop ? dropout_->keepScale() : 1.0f;
  parallelRanges(output.rows(), output.size(), 1, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
    if (drop) {
      addBiasReluAndDrop(*dropout_, bias_.value.data(), output, begin, end);
    } else {
      addBiasAndActivateRows(activation_, bias_.value, output, begin, end);
    }
  });
  if (drop) dropout_->advance(static_cast<std::uint64_t>(output.size()));
}

void Linear::backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput,
                      MatrixRef* gradInput, bool parameterGradients) {
  // gradOutput becomes dLoss/d(pre-activation) in place, with the bias gradient in the same pass.
  float* biasGrad = nullptr;
  if (parameterGradients) {
    bias_.grad.setZero();
    biasGrad = bias_.grad.data();
  }
  const float keepScale = lastKeepScale_;
  // Without an activation gradOutput already is dLoss/d(pre-activation): a pass only for the bias.
  const auto columns = [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
    backpropagateColumns(activation_, keepScale, output, gradOutput, begin, end, biasGrad);
  };
  if (activation_ != Activation::Identity || biasGrad != nullptr) {
    parallelRanges(gradOutput.cols(), gradOutput.size(), 16, columns);
  }
  if (parameterGradients) gemm(gradOutput, true, input, false, weight_.grad);
  if (gradInput != nullptr) gemm(gradOutput, false, weight_.value, false, *gradInput);
}

}  // namespace corimp::nn
