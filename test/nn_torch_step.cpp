// The C++ half of check_nn_torch.py: reads named float arrays written by the script, runs Adam steps
// and full training steps with corimp::nn, and writes the results for the script to compare with torch
// (file format: array_file.h).
#include <iostream>
#include <string>

#include "array_file.h"

#include "corimp/nn/adam.h"
#include "corimp/nn/loss.h"
#include "corimp/nn/mlp.h"

namespace {

using corimp::MatrixF;
using corimp::test::Arrays;
using corimp::test::readArrays;
using corimp::test::writeArrays;

float scalar(const Arrays& arrays, const std::string& name) { return arrays.at(name)(0, 0); }

// Adam alone: three steps of one parameter from the given gradients, with and without weight decay.
void adamSteps(const Arrays& in, Arrays& out) {
  for (const std::string variant : {"plain", "decay"}) {
    corimp::nn::Parameter parameter{"weight", in.at("adam/param"), MatrixF()};
    corimp::nn::AdamOptions options;
    options.learning_rate = scalar(in, "adam/lr");
    options.weight_decay = variant == "decay" ? scalar(in, "adam/weight_decay") : 0.0f;
    corimp::nn::Adam adam({&parameter}, options);
    for (int step = 0; step < 3; ++step) {
      parameter.grad = in.at("adam/grad" + std::to_string(step));
      adam.step();
      out["adam_" + variant + "/param" + std::to_string(step)] = parameter.value;
    }
  }
}

// Training steps of the fixed network: forward, loss, backward, Adam; `loss` is "huber" or "mse".
void trainingSteps(const Arrays& in, const std::string& loss, Arrays& out) {
  const MatrixF& x = in.at("x");
  const MatrixF& y = in.at("y");
  corimp::nn::Mlp net(x.cols(), 0);
  net.linear(in.at("layer0/weight").rows()).relu();
  net.linear(in.at("layer1/weight").rows()).tanh();
  net.linear(y.cols()).clamp(scalar(in, "clamp_low"), scalar(in, "clamp_high"));
  corimp::ModelState weights{in, {}};
  net.loadParameters(weights);
  corimp::nn::AdamOptions options;
  options.learning_rate = scalar(in, "lr");
  corimp::nn::Adam adam(net.parameters(), options);
  const float delta = scalar(in, "huber_delta");
  for (int step = 0; step < 2; ++step) {
    const std::string prefix = loss + "/step" + std::to_string(step) + "/";
    const auto prediction = net.forward(x, corimp::nn::Mode::Train);
    out[prefix + "output"] = prediction;
    const float value = loss == "huber" ? corimp::nn::huberLoss(prediction, y, delta, net.outputGradient())
                                        : corimp::nn::mseLoss(prediction, y, net.outputGradient());
    out[prefix + "loss"] = MatrixF::Constant(1, 1, value);
    net.backward(corimp::nn::Gradients::ParametersAndInput);
    out[prefix + "input_grad"] = net.inputGradient();
    for (std::size_t i = 0; i < net.parameters().size(); ++i) {
      out[prefix + "grad" + std::to_string(i)] = net.parameters()[i]->grad;
    }
    adam.step();
    corimp::ModelState updated;
    net.saveParameters(updated);
    for (const auto& [name, values] : updated.arrays) out[prefix + "updated/" + name] = values;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: nn_torch_step <inputs.bin> <outputs.bin>\n";
    return 2;
  }
  try {
    const Arrays in = readArrays(argv[1]);
    Arrays out;
    adamSteps(in, out);
    trainingSteps(in, "huber", out);
    trainingSteps(in, "mse", out);
    writeArrays(argv[2], out);
  } catch (const std::exception& e) {
    std::cerr << "nn_torch_step: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
