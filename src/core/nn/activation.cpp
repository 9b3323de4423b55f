#include "corimp/nn/activation.h"

namespace corimp::nn {
namespace {

// output = f(pre) for any Eigen expression `pre`, so Linear's bias add fuses into the same pass.
template <class Expression>
void assignActivated(Activation activation, const Expression& pre, MatrixRef output) {
  switch (activation) {
    case Activation::Identity:
      output = pre;
      return;
    case Activation::Relu:
      output = pre.cwiseMax(0.0f);
      return;
    case Activation::Tanh:
      output = pre.array().tanh().matrix();
      return;
  }
}

}  // namespace

std::string activationName(Activation activation) {
  switch (activation) {
    case Activation::Relu:
      return "ReLU";
    case Activation::Tanh:
      return "Tanh";
    case Activation::Identity:
      break;
  }
  return "";
}

void activate(Activation activation, const ConstMatrixRef& input, MatrixRef output) {
  assignActivated(activation, input, output);
}

void addBiasAndActivate(Activation activation, const ConstMatrixRef& bias, MatrixRef values) {
  assignActivated(activation, values.rowwise() + bias.row(0), values);
}

void multiplyByActivationDerivative(Activation activation, const ConstMatrixRef& output, MatrixRef grad) {
  switch (activation) {
    case Activation::Identity:
      return;
    case Activation::Relu:
      grad = (output.array() > 0.0f).select(grad.array(), 0.0f).matrix();
      return;
    case Activation::Tanh:
      grad.array() *= 1.0f - output.array().square();
      return;
  }
}

void ActivationLayer::forward(const ConstMatrixRef& input, MatrixRef output, Mode) {
  activate(activation_, input, output);
}

void ActivationLayer::backward(const ConstMatrixRef&, const ConstMatrixRef& output, MatrixRef gradOutput,
                               MatrixRef* gradInput, bool) {
  if (gradInput == nullptr) return;
  multiplyByActivationDerivative(activation_, output, gradOutput);
  *gradInput = gradOutput;
}

}  // namespace corimp::nn
