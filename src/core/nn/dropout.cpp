#include "corimp/nn/dropout.h"

#include <cmath>
#include <sstream>

#include "blas.h"
#include "corimp/data/error.h"

namespace corimp::nn {

Dropout::Dropout(float probability, std::uint64_t seed) : probability_(probability), rng_(seed) {
  if (!(probability >= 0.0f && probability < 1.0f)) {
    throw Error("Dropout: probability must be in [0, 1), got " + std::to_string(probability));
  }
  const double threshold = std::round(static_cast<double>(probability) * 4294967296.0);
  dropBelow_ = static_cast<std::uint32_t>(std::min(threshold, 4294967295.0));
}

std::string Dropout::describe() const {
  std::ostringstream text;
  text << "Dropout(" << probability_ << ")";
  return text.str();
}

void Dropout::forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) {
  lastForwardTrained_ = mode == Mode::Train && probability_ > 0.0f;
  if (!lastForwardTrained_) {
    output = input;
    return;
  }
  auto keep = scratch(keepScale_, input.rows(), input.cols());
  const float scale = 1.0f / (1.0f - probability_);
  float* entries = keep.data();
  const Eigen::Index count = keep.size();
  // One 64-bit draw decides two entries: the generator is the cost here, not the multiply.
  Eigen::Index i = 0;
  for (; i + 1 < count; i += 2) {
    const std::uint64_t bits = rng_();
    entries[i] = static_cast<std::uint32_t>(bits) < dropBelow_ ? 0.0f : scale;
    entries[i + 1] = static_cast<std::uint32_t>(bits >> 32) < dropBelow_ ? 0.0f : scale;
  }
  if (i < count) entries[i] = static_cast<std::uint32_t>(rng_()) < dropBelow_ ? 0.0f : scale;
  output = input.cwiseProduct(keep);
}

void Dropout::backward(const ConstMatrixRef&, const ConstMatrixRef&, MatrixRef gradOutput, MatrixRef* gradInput,
                       bool) {
  if (gradInput == nullptr) return;
  if (lastForwardTrained_) {
    *gradInput = gradOutput.cwiseProduct(scratch(keepScale_, gradOutput.rows(), gradOutput.cols()));
  } else {
    *gradInput = gradOutput;
  }
}

}  // namespace corimp::nn
