#include "corimp/nn/clamp.h"

#include <sstream>

#include "corimp/data/error.h"

namespace corimp::nn {

Clamp::Clamp(float low, float high) : low_(low), high_(high) {
  if (!(low <= high)) {
    throw Error("Clamp: low bound " + std::to_string(low) + " is above high bound " + std::to_string(high));
  }
}

std::string Clamp::describe() const {
  std::ostringstream text;
  text << "Clamp(" << low_ << ", " << high_ << ")";
  return text.str();
}

void Clamp::forward(const ConstMatrixRef& input, MatrixRef output, Mode) {
  output = input.cwiseMax(low_).cwiseMin(high_);
}

void Clamp::backward(const ConstMatrixRef& input, const ConstMatrixRef&, MatrixRef gradOutput, MatrixRef* gradInput,
                     bool) {
  if (gradInput == nullptr) return;
  *gradInput = (input.array() >= low_ && input.array() <= high_).select(gradOutput.array(), 0.0f).matrix();
}

}  // namespace corimp::nn
