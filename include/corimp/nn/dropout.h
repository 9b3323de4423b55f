#pragma once
// Inverted dropout: active only in Mode::Train, so evaluation needs no rescaling.

#include <cstdint>

#include "corimp/nn/layer.h"

namespace corimp::nn {

/// \brief Zeroes each entry with probability p in training and scales survivors by 1/(1-p).
class Dropout : public Layer {
 public:
  /// Throws Error unless 0 <= probability < 1.
  Dropout(float probability, std::uint64_t seed);

  float probability() const { return probability_; }
  std::string describe() const override;
  Eigen::Index outputDim(Eigen::Index inputDim) const override { return inputDim; }
  void forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) override;
  void backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput,
                MatrixRef* gradInput, bool parameterGradients) override;

 private:
  float probability_;
  std::uint32_t dropBelow_;  ///< a uniform 32-bit draw below this drops the entry
  // Masks come from splitmix64(seed + counter): a counter-based generator vectorises, whereas
  // mt19937_64 cost 2-6 ms per million entries, 5-10% of a CORIMP training step.
  std::uint64_t seed_;
  std::uint64_t draws_ = 0;  ///< 64-bit draws consumed so far
  MatrixF keepScale_;        ///< 0 or 1/(1-p) per entry of the last training forward; grows, never shrinks
  bool lastForwardTrained_ = false;
};

}  // namespace corimp::nn
