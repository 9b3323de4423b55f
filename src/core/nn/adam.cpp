#include "corimp/nn/adam.h"

#include <cmath>

#include "corimp/data/error.h"
#include "kernels/kernels.h"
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
  const AdamStep scalars{options_.beta1,  options_.beta2,   stepSize,
                         correction2Sqrt, options_.epsilon, options_.weight_decay};
  const auto update = kernels().adam;
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    Parameter& parameter = *parameters_[i];
    float* value = parameter.value.data();
    const float* grad = parameter.grad.data();
    float* first = firstMoments_[i].data();
    float* second = secondMoments_[i].data();
    // Element-wise, so splitting a large parameter over threads changes no bits.
    parallelRanges(parameter.value.size(), parameter.value.size(), 64, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
      update(value + begin, grad + begin, first + begin, second + begin, end - begin, scalars);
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
