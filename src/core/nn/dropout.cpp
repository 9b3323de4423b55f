#include "corimp/nn/dropout.h"

#include <cmath>
#include <sstream>

#include "blas.h"
#include "corimp/data/error.h"

namespace corimp::nn {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x *= 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

Dropout::Dropout(float probability, std::uint64_t seed) : probability_(probability), seed_(seed) {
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
  // One 64-bit draw decides two entries.
  const Eigen::Index pairs = (count + 1) / 2;
  const std::uint64_t base = seed_ + draws_;
  for (Eigen::Index i = 0; i < count / 2; ++i) {
    const std::uint64_t bits = splitmix64(base + static_cast<std::uint64_t>(i));
    entries[2 * i] = static_cast<std::uint32_t>(bits) < dropBelow_ ? 0.0f : scale;
    entries[2 * i + 1] = static_cast<std::uint32_t>(bits >> 32) < dropBelow_ ? 0.0f : scale;
  }
  if (count % 2 != 0) {
    const std::uint64_t bits = splitmix64(base + static_cast<std::uint64_t>(count / 2));
    entries[count - 1] = static_cast<std::uint32_t>(bits) < dropBelow_ ? 0.0f : scale;
  }
  draws_ += static_cast<std::uint64_t>(pairs);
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
