#include "corimp/nn/adam.h"

#include <cmath>

#include "corimp/data/error.h"
#include "parallel.h"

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
    Parameter& parameter = *parameters_[i];
    // Element-wise, so splitting a large parameter over threads changes no bits.
    parallelRanges(parameter.value.size(), parameter.value.size(), 64, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
      auto slice = [begin, end](MatrixF& m) { return Eigen::Map<Eigen::ArrayXf>(m.data() + begin, end - begin); };
      auto value = slice(parameter.value);
      const auto gradient = slice(parameter.grad) + options_.weight_decay * value;
      auto first = slice(firstMoments_[i]);
      auto second = slice(secondMoments_[i]);
      first = first * beta1 + gradient * (1.0f - beta1);
      second = second * beta2 + gradient.square() * (1.0f - beta2);
      value -= stepSize * (first / (second.sqrt() / correction2Sqrt + options_.epsilon));
    });
  }
}

void Adam::saveState(ModelState& state, const std::string& prefix) const {
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    state.arrays[prefix + "m" + std::to_string(i)] = firstMoments_[i];
    state.arrays[prefix + "v" + std::to_string(i)] = secondMoments_[i];
  }
  state.setNumber(prefix + "steps", static_cast<double>(steps_));
}

void Adam::loadState(const ModelState& state, const std::string& prefix) {
  auto load = [&](const std::string& name, MatrixF& moment) {
    const MatrixF& stored = state.array(name);
    if (stored.rows() != moment.rows() || stored.cols() != moment.cols()) {
      throw Error("model: array '" + name + "' is " + std::to_string(stored.rows()) + "x" +
                  std::to_string(stored.cols()) + ", optimiser expects " + std::to_string(moment.rows()) + "x" +
                  std::to_string(moment.cols()));
    }
    moment = stored;
  };
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    load(prefix + "m" + std::to_string(i), firstMoments_[i]);
    load(prefix + "v" + std::to_string(i), secondMoments_[i]);
  }
  steps_ = static_cast<std::int64_t>(state.number(prefix + "steps"));
}

}  // namespace corimp::nn
