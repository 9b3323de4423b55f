#include "corimp/nn/dropout.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "blas.h"
#include "corimp/data/error.h"
#include "parallel.h"

namespace corimp::nn {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x *= 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

DropoutMask::DropoutMask(float probability, std::uint64_t seed)
    : probability_(probability), keepScale_(1.0f / (1.0f - probability)), seed_(seed) {
  if (!(probability >= 0.0f && probability < 1.0f)) {
    throw Error("Dropout: probability must be in [0, 1), got " + std::to_string(probability));
  }
  const double threshold = std::round(static_cast<double>(probability) * 4294967296.0);
  dropBelow_ = static_cast<std::uint32_t>(std::min(threshold, 4294967295.0));
}

void DropoutMask::fill(std::uint64_t first, std::ptrdiff_t count, float* out) const {
  if (count <= 0) return;
  const std::uint64_t base = seed_ + offset_;
  const float scale = keepScale_;
  const std::uint32_t below = dropBelow_;
  auto decide = [below, scale](std::uint32_t bits) { return bits < below ? 0.0f : scale; };
  std::uint64_t entry = first;
  const std::uint64_t end = first + static_cast<std::uint64_t>(count);
  if (entry % 2 != 0) {  // the slice starts on the high half of a pair
    *out++ = decide(static_cast<std::uint32_t>(splitmix64(base + entry / 2) >> 32));
    ++entry;
  }
  const std::uint64_t firstPair = entry / 2;
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>((end - entry) / 2);
  for (std::ptrdiff_t i = 0; i < pairs; ++i) {
    const std::uint64_t bits = splitmix64(base + firstPair + static_cast<std::uint64_t>(i));
    out[2 * i] = decide(static_cast<std::uint32_t>(bits));
    out[2 * i + 1] = decide(static_cast<std::uint32_t>(bits >> 32));
  }
  entry += 2 * static_cast<std::uint64_t>(pairs);
  if (entry < end) out[2 * pairs] = decide(static_cast<std::uint32_t>(splitmix64(base + entry / 2)));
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

void Dropout::backward(const ConstMatrixRef&, const ConstMatrixRef&, MatrixRef gradOutput, MatrixRef* gradInput,
                       bool) {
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
