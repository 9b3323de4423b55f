#include "corimp/nn/adam.h"

#include <cmath>

namespace corimp::nn {

Adam::Adam(std::vector<Parameter*> parameters, AdamOptions options)
    : parameters_(std::move(parameters)), options_(options) {
  for (const Parameter* parameter : parameters_) {
    firstMoments_.push_back(MatrixF::Zero(parameter->value.rows(), parameter->value.cols()));
    secondMoments_.push_back(MatrixF::Zero(parameter->value.rows(), parameter->value.cols()));
  }
}

void Adam::step() {
  ++steps_;
  // torch.optim.Adam (single-tensor path): corrections in double, applied as float scalars.
  const double correction1 = 1.0 - std::pow(static_cast<double>(options_.beta1), static_cast<double>(steps_));
  const double correction2 = 1.0 - std::pow(static_cast<double>(options_.beta2), static_cast<double>(steps_));
  const float stepSize = static_cast<float>(options_.learning_rate / correction1);
  const float correction2Sqrt = static_cast<float>(std::sqrt(correction2));
  const float beta1 = options_.beta1;
  const float beta2 = options_.beta2;
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    auto value = parameters_[i]->value.array();
    const auto gradient = parameters_[i]->grad.array() + options_.weight_decay * value;
    auto first = firstMoments_[i].array();
    auto second = secondMoments_[i].array();
    first = first * beta1 + gradient * (1.0f - beta1);
    second = second * beta2 + gradient.square() * (1.0f - beta2);
    value -= stepSize * (first / (second.sqrt() / correction2Sqrt + options_.epsilon));
  }
}

}  // namespace corimp::nn
