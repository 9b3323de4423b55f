#pragma once
// Inverted dropout: active only in Mode::Train, so evaluation needs no rescaling.

#include <cstddef>
#include <cstdint>

#include "corimp/nn/layer.h"

namespace corimp::nn {

/// \brief The keep/drop decisions of inverted dropout, one draw per training forward pass.
///
/// Entry e (row-major index) of a draw is dropped when a 32-bit half of splitmix64(seed + offset + e/2)
/// falls below p * 2^32; pairs of entries share one 64-bit draw. A counter-based generator vectorises
/// and can be evaluated for any slice of the entries, so threads fill disjoint rows of one mask, where
/// mt19937_64 cost 2-6 ms per million entries, 5-10% of a CORIMP training step.
class DropoutMask {
 public:
  /// Throws Error unless 0 <= probability < 1.
  DropoutMask(float probability, std::uint64_t seed);

  float probability() const { return probability_; }
  /// What a kept entry is multiplied by: 1 / (1 - p).
  float keepScale() const { return keepScale_; }
  /// out[i] = 0 (dropped) or keepScale() for entries first .. first + count - 1 of the current draw.
  void fill(std::uint64_t first, std::ptrdiff_t count, float* out) const;
  /// Moves on to the next draw, after one of `entries` entries.
  void advance(std::uint64_t entries) { offset_ += (entries + 1) / 2; }

 private:
  float probability_;
  float keepScale_;
  std::uint32_t dropBelow_;  ///< a uniform 32-bit draw below this drops the entry
  std::uint64_t seed_;
  std::uint64_t offset_ = 0;  ///< 64-bit draws consumed by earlier passes
};

/// \brief Zeroes each entry with probability p in training and scales survivors by 1/(1-p).
///
/// Mlp fuses a dropout that directly follows a Linear+ReLU into that Linear (same mask stream); this
/// layer serves every other position.
class Dropout : public Layer {
 public:
  /// Throws Error unless 0 <= probability < 1.
  Dropout(float probability, std::uint64_t seed);

  float probability() const { return mask_.probability(); }
  std::string describe() const override;
  Eigen::Index outputDim(Eigen::Index inputDim) const override { return inputDim; }
  void forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) override;
  void backward(const ConstMatrixRef& input, const ConstMatrixRef& output, MatrixRef gradOutput, MatrixRef* gradInput,
                bool parameterGradients) override;

 private:
  DropoutMask mask_;
  MatrixF keepScale_;  ///< 0 or 1/(1-p) per entry of the last training forward; grows, never shrinks
  bool lastForwardTrained_ = false;
};

/// "Dropout(p)", as Dropout::describe and a fused Linear print it.
std::string dropoutName(float probability);

}  // namespace corimp::nn
