#include "corimp/nn/mlp.h"

#include <utility>

#include "blas.h"
#include "corimp/data/error.h"
#include "corimp/nn/clamp.h"
#include "corimp/nn/dropout.h"

namespace corimp::nn {
namespace {

std::string shapeText(const MatrixF& m) { return std::to_string(m.rows()) + "x" + std::to_string(m.cols()); }

// Buffers are allocated capacity x width, so their first `rows` rows are one contiguous block.
Eigen::Map<MatrixF> firstRows(MatrixF& buffer, Eigen::Index rows) {
  return Eigen::Map<MatrixF>(buffer.data(), rows, buffer.cols());
}
Eigen::Map<const MatrixF> firstRows(const MatrixF& buffer, Eigen::Index rows) {
  return Eigen::Map<const MatrixF>(buffer.data(), rows, buffer.cols());
}

}  // namespace

Mlp::Mlp(Eigen::Index inputDim, std::uint64_t seed) : inputDim_(inputDim), rng_(seed), widths_{inputDim} {
  if (inputDim < 1) throw Error("Mlp: input dim must be positive, got " + std::to_string(inputDim));
}

Mlp& Mlp::linear(Eigen::Index outputDim) { return add(std::make_unique<Linear>(this->outputDim(), outputDim, rng_)); }
Mlp& Mlp::relu() { return activation(Activation::Relu); }
Mlp& Mlp::tanh() { return activation(Activation::Tanh); }
Mlp& Mlp::dropout(float probability) {
  const std::uint64_t seed = rng_();
  if (!layers_.empty()) {
    auto* previous = dynamic_cast<Linear*>(layers_.back().get());
    if (previous != nullptr && previous->activation() == Activation::Relu && !previous->hasDropout()) {
      previous->fuseDropout(probability, seed);  // one pass instead of two, and no mask kept for backward
      return *this;
    }
  }
  return add(std::make_unique<Dropout>(probability, seed));
}
Mlp& Mlp::clamp(float low, float high) { return add(std::make_unique<Clamp>(low, high)); }

Mlp& Mlp::activation(Activation activation) {
  if (!layers_.empty()) {
    auto* previous = dynamic_cast<Linear*>(layers_.back().get());
    if (previous != nullptr && previous->activation() == Activation::Identity) {
      previous->fuseActivation(activation);
      return *this;
    }
  }
  return add(std::make_unique<ActivationLayer>(activation));
}

Mlp& Mlp::add(std::unique_ptr<Layer> layer) {
  widths_.push_back(layer->outputDim(widths_.back()));
  const std::vector<Parameter*> layerParameters = layer->parameters();
  if (!layerParameters.empty()) {
    parameterLayers_.push_back(layer.get());
    parameters_.insert(parameters_.end(), layerParameters.begin(), layerParameters.end());
  }
  layers_.push_back(std::move(layer));
  outputs_.emplace_back();
  gradients_.emplace_back();
  capacity_ = 0;  // the buffers are re-sized for the new shape at the next forward/backward
  gradientCapacity_ = 0;
  return *this;
}

std::string Mlp::describe() const {
  std::string text;
  for (const auto& layer : layers_) text += (text.empty() ? "" : " -> ") + layer->describe();
  return text;
}

double Mlp::multiplyAddsPerRow() const {
  double total = 0.0;
  for (const Parameter* parameter : parameters_) {
    if (parameter->name == "weight") total += static_cast<double>(parameter->value.size());
  }
  return total;
}

void Mlp::ensureCapacity(Eigen::Index rows) {
  if (rows <= capacity_) return;
  input_.resize(rows, inputDim_);
  for (std::size_t i = 0; i < layers_.size(); ++i) outputs_[i].resize(rows, widths_[i + 1]);
  capacity_ = rows;
}

// Separate from ensureCapacity so networks that only run forward (target networks, the live repair
// node, imputation) never hold gradient buffers.
void Mlp::ensureGradientCapacity(Eigen::Index rows) {
  if (rows <= gradientCapacity_) return;
  inputGradient_.resize(rows, inputDim_);
  for (std::size_t i = 0; i < layers_.size(); ++i) gradients_[i].resize(rows, widths_[i + 1]);
  gradientCapacity_ = rows;
}

Eigen::Map<const MatrixF> Mlp::forward(const ConstMatrixRef& input, Mode mode) {
  if (layers_.empty()) throw Error("Mlp::forward: the network has no layers");
  if (input.cols() != inputDim_) {
    throw Error("Mlp::forward: input has " + std::to_string(input.cols()) + " columns, network expects " +
                std::to_string(inputDim_));
  }
  const Eigen::Index rows = input.rows();
  ensureCapacity(rows);
  rows_ = rows;
  firstRows(input_, rows) = input;
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const MatrixF& layerInput = i == 0 ? input_ : outputs_[i - 1];
    layers_[i]->forward(firstRows(layerInput, rows), firstRows(outputs_[i], rows), mode);
  }
  return firstRows(std::as_const(outputs_.back()), rows);
}

Eigen::Map<MatrixF> Mlp::outputGradient() {
  if (rows_ == 0) throw Error("Mlp::outputGradient: call forward first");
  ensureGradientCapacity(rows_);
  return firstRows(gradients_.back(), rows_);
}

void Mlp::backward(Gradients what) {
  if (rows_ == 0) throw Error("Mlp::backward: call forward first");
  ensureGradientCapacity(rows_);
  const bool parameterGradients = what != Gradients::Input;
  const bool wantInputGradient = what != Gradients::Parameters;
  for (std::size_t i = layers_.size(); i-- > 0;) {
    const MatrixF& layerInput = i == 0 ? input_ : outputs_[i - 1];
    MatrixRef gradInput = firstRows(i == 0 ? inputGradient_ : gradients_[i - 1], rows_);
    const bool needGradInput = i > 0 || wantInputGradient;
    layers_[i]->backward(firstRows(layerInput, rows_), firstRows(outputs_[i], rows_), firstRows(gradients_[i], rows_),
                         needGradInput ? &gradInput : nullptr, parameterGradients);
  }
  inputGradientRows_ = wantInputGradient ? rows_ : 0;
}

void Mlp::backward(const ConstMatrixRef& gradOutput, Gradients what) {
  Eigen::Map<MatrixF> destination = outputGradient();
  if (gradOutput.rows() != destination.rows() || gradOutput.cols() != destination.cols()) {
    throw Error("Mlp::backward: output gradient is " + std::to_string(gradOutput.rows()) + "x" +
                std::to_string(gradOutput.cols()) + ", last output was " + std::to_string(destination.rows()) + "x" +
                std::to_string(destination.cols()));
  }
  destination = gradOutput;
  backward(what);
}

Eigen::Map<const MatrixF> Mlp::inputGradient() const {
  if (inputGradientRows_ == 0) throw Error("Mlp::inputGradient: the last backward did not compute it");
  return firstRows(inputGradient_, inputGradientRows_);
}

void Mlp::checkSameShape(const Mlp& other, const char* operation) const {
  bool same = parameters_.size() == other.parameters_.size();
  for (std::size_t i = 0; same && i < parameters_.size(); ++i) {
    same = parameters_[i]->value.rows() == other.parameters_[i]->value.rows() &&
           parameters_[i]->value.cols() == other.parameters_[i]->value.cols();
  }
  if (!same) {
    throw Error(std::string("Mlp::") + operation + ": networks differ in shape (" + describe() + " vs " +
                other.describe() + ")");
  }
}

void Mlp::copyParametersFrom(const Mlp& source) {
  checkSameShape(source, "copyParametersFrom");
  for (std::size_t i = 0; i < parameters_.size(); ++i) parameters_[i]->value = source.parameters_[i]->value;
}

void Mlp::softUpdateFrom(const Mlp& source, float tau) {
  checkSameShape(source, "softUpdateFrom");
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    MatrixF& target = parameters_[i]->value;
    target = tau * source.parameters_[i]->value + (1.0f - tau) * target;
  }
}

void Mlp::saveParameters(ModelState& state, const std::string& prefix) const {
  for (std::size_t k = 0; k < parameterLayers_.size(); ++k) {
    for (const Parameter* parameter : parameterLayers_[k]->parameters()) {
      state.arrays[prefix + "layer" + std::to_string(k) + "/" + parameter->name] = parameter->value;
    }
  }
}

void Mlp::loadParameters(const ModelState& state, const std::string& prefix) {
  for (std::size_t k = 0; k < parameterLayers_.size(); ++k) {
    for (Parameter* parameter : parameterLayers_[k]->parameters()) {
      const std::string name = prefix + "layer" + std::to_string(k) + "/" + parameter->name;
      const MatrixF& stored = state.array(name);
      if (stored.rows() != parameter->value.rows() || stored.cols() != parameter->value.cols()) {
        throw Error("model: array '" + name + "' is " + shapeText(stored) + ", network expects " +
                    shapeText(parameter->value));
      }
      parameter->value = stored;
    }
  }
}

}  // namespace corimp::nn
