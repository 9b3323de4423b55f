#include "corimp/nn/dropout.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "blas.h"
#include "corimp/data/error.h"
#include "kernels/kernels.h"
#include "parallel.h"

namespace corimp::nn {

DropoutMask::DropoutMask(float probability, std::uint64_t seed)
    : probability_(probability), keepScale_(1.0f / (1.0f - probability)), seed_(seed) {
  if (!(probability >= 0.0f && probability < 1.0f)) {
    throw Error("Dropout: probability must be in [0, 1), got " + std::to_string(probability));
  }
  const double threshold = std::round(static_cast<double>(probability) * 4294967296.0);
  dropBelow_ = static_cast<std::uint32_t>(std::min(threshold, 4294967295.0));
}

void DropoutMask::fill(std::uint64_t first, std::ptrdiff_t count, float* out) const {
  kernels().dropoutKeep(seed_ + offset_, first, count, dropBelow_, keepScale_, out);
}

std::string dropoutName(float probability) {
  std::ostringstream text;
  text << "Dropout(" << probability << ")";
  return text.str();
}

Dropout::Dropout(float probability, std::uint64_t seed) : mask_(probability, seed) {}

std::string Dropout::describe() const { return dropoutName(mask_.probability()); }

void Dropout::forward(const ConstMatrixRef& input, MatrixRef output, Mode mode) {
  lastForwardTrained_ = mode == Mode::Train && mask_.probability() > 0.0f;
  if (!lastForwardTrained_) {
    output = input;
    return;
  }
  auto keep = scratch(keepScale_, input.rows(), input.cols());
  const Eigen::Index cols = input.cols();
  parallelRanges(input.rows(), input.size(), 1, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
    const Eigen::Index rows = end - begin;
    mask_.fill(static_cast<std::uint64_t>(begin * cols), rows * cols, keep.data() + begin * cols);
    output.middleRows(begin, rows) = input.middleRows(begin, rows).cwiseProduct(keep.middleRows(begin, rows));
  });
  mask_.advance(static_cast<std::uint64_t>(input.size()));
}

void Dropout::backward(const ConstMatrixRef&, const ConstMatrixRef&, MatrixRef gradOutput, MatrixRef* gradInput, bool) {
  if (gradInput == nullptr) return;
  if (!lastForwardTrained_) {
    *gradInput = gradOutput;
    return;
  }
  auto keep = scratch(keepScale_, gradOutput.rows(), gradOutput.cols());
  parallelRanges(gradOutput.rows(), gradOutput.size(), 1, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
    gradInput->middleRows(begin, end - begin) =
        gradOutput.middleRows(begin, end - begin).cwiseProduct(keep.middleRows(begin, end - begin));
  });
}

}  // namespace corimp::nn
