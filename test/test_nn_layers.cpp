// Gradients of every nn layer and loss against central finite differences, plus the Mlp container's
// bookkeeping (fusion, buffers, parameter copy, save/load).
//
// Tolerances: the probe is f = sum(R .* output) accumulated in double, with float forward passes. A
// central difference with step h ~ 1e-2 then carries a rounding error of about
// (#outputs * 1e-7) / h ~ 1e-5 and, for smooth layers, a truncation error h^2 f''' / 6 ~ 2e-5. The check
// |fd - analytic| <= 3e-4 + 3e-3 |analytic| sits an order of magnitude above that noise, and every test
// also asserts that the same check REJECTS the analytic gradient scaled by 1.02, so a 2% error (a
// missing factor, a transposed weight, a wrong derivative) cannot pass.
#include <gtest/gtest.h>

#include <cblas.h>

#include <functional>
#include <random>

#include "corimp/data/error.h"
#include "corimp/nn/activation.h"
#include "corimp/nn/adam.h"
#include "corimp/nn/clamp.h"
#include "corimp/nn/dropout.h"
#include "corimp/nn/linear.h"
#include "corimp/nn/loss.h"
#include "corimp/nn/mlp.h"

namespace corimp::nn {
namespace {

constexpr float kStep = 1e-2f;
constexpr double kAbsoluteTolerance = 3e-4;
constexpr double kRelativeTolerance = 3e-3;

MatrixF uniformMatrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng, float low = -1.0f,
                      float high = 1.0f) {
  std::uniform_real_distribution<float> uniform(low, high);
  MatrixF m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = uniform(rng);
  return m;
}

// Worst |fd - analytic| / (atol + rtol |analytic|) over all entries: <= 1 means the gradient passes.
double worstViolation(const MatrixF& analytic, const MatrixD& numeric, double scaleAnalytic = 1.0) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < analytic.size(); ++i) {
    const double a = scaleAnalytic * analytic.data()[i];
    const double allowed = kAbsoluteTolerance + kRelativeTolerance * std::abs(a);
    worst = std::max(worst, std::abs(numeric.data()[i] - a) / allowed);
  }
  return worst;
}

// Central differences of `probe` with respect to every entry of `values` (perturbed in place).
MatrixD numericGradient(MatrixF& values, const std::function<double()>& probe) {
  MatrixD numeric(values.rows(), values.cols());
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const float original = values.data()[i];
    values.data()[i] = original + kStep;
    const double up = probe();
    const float upValue = values.data()[i];
    values.data()[i] = original - kStep;
    const double down = probe();
    const float downValue = values.data()[i];
    values.data()[i] = original;
    // divide by the step float arithmetic actually took, not the nominal one
    numeric.data()[i] = (up - down) / (static_cast<double>(upValue) - static_cast<double>(downValue));
  }
  return numeric;
}

void expectGradientMatches(const MatrixF& analytic, const MatrixD& numeric, const std::string& what) {
  EXPECT_LE(worstViolation(analytic, numeric), 1.0) << what << "\nanalytic\n" << analytic << "\nnumeric\n" << numeric;
  EXPECT_GT(worstViolation(analytic, numeric, 1.02), 1.0) << what << ": check too loose to see a 2% error";
}

double projected(const MatrixF& output, const MatrixF& projection) {
  return (output.cast<double>().array() * projection.cast<double>().array()).sum();
}

// Checks dInput and every parameter gradient of `layer` at `input` against finite differences.
void checkLayer(Layer& layer, MatrixF input, const std::string& what, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  const Eigen::Index outputDim = layer.outputDim(input.cols());
  const MatrixF projection = uniformMatrix(input.rows(), outputDim, rng);
  MatrixF output(input.rows(), outputDim);
  auto probe = [&] {
    layer.forward(input, output, Mode::Eval);
    return projected(output, projection);
  };
  probe();
  MatrixF gradOutput = projection;
  MatrixF gradInput(input.rows(), input.cols());
  MatrixRef gradInputRef(gradInput);
  layer.backward(input, output, gradOutput, &gradInputRef, true);
  expectGradientMatches(gradInput, numericGradient(input, probe), what + " dInput");
  for (Parameter* parameter : layer.parameters()) {
    const MatrixF analytic = parameter->grad;
    expectGradientMatches(analytic, numericGradient(parameter->value, probe), what + " d" + parameter->name);
  }
}

// Inputs with every entry at least `margin` from each of `kinks`, so no difference step crosses one.
MatrixF inputsAwayFrom(Eigen::Index rows, Eigen::Index cols, std::initializer_list<float> kinks, float margin,
                       std::mt19937_64& rng) {
  MatrixF m = uniformMatrix(rows, cols, rng, -1.5f, 1.5f);
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    for (float kink : kinks) {
      float& v = m.data()[i];
      if (std::abs(v - kink) < margin) v = kink + (v >= kink ? margin : -margin);
    }
  }
  return m;
}

TEST(NnLayers, LinearGradientsForEveryFusedActivation) {
  for (Activation activation : {Activation::Identity, Activation::Relu, Activation::Tanh}) {
    // ReLU has a kink: draw until every pre-activation is clear of it by more than any step moves it.
    for (std::uint64_t seed = 1;; ++seed) {
      ASSERT_LT(seed, 200u) << "no kink-free draw found";
      std::mt19937_64 rng(seed);
      Linear linear(5, 4, rng);
      linear.fuseActivation(activation);
      const MatrixF input = uniformMatrix(6, 5, rng);
      const MatrixF pre = (input * linear.weight().value.transpose()).rowwise() + linear.bias().value.row(0);
      if (activation == Activation::Relu && pre.cwiseAbs().minCoeff() < 4 * kStep) continue;
      checkLayer(linear, input, "Linear" + activationName(activation));
      break;
    }
  }
}

TEST(NnLayers, StandaloneActivationGradients) {
  std::mt19937_64 rng(3);
  ActivationLayer relu(Activation::Relu);
  checkLayer(relu, inputsAwayFrom(5, 7, {0.0f}, 4 * kStep, rng), "ReLU");
  ActivationLayer tanh(Activation::Tanh);
  checkLayer(tanh, uniformMatrix(5, 7, rng, -2.0f, 2.0f), "Tanh");
}

TEST(NnLayers, ClampGradientAndBounds) {
  std::mt19937_64 rng(4);
  Clamp clamp(-0.5f, 0.75f);
  checkLayer(clamp, inputsAwayFrom(6, 3, {-0.5f, 0.75f}, 4 * kStep, rng), "Clamp");

  // torch.clamp lets the gradient through at the bounds themselves
  MatrixF input(1, 4);
  input << -0.5f, 0.75f, -2.0f, 3.0f;
  MatrixF output(1, 4), gradOutput = MatrixF::Ones(1, 4), gradInput(1, 4);
  clamp.forward(input, output, Mode::Train);
  EXPECT_EQ(output, (MatrixF(1, 4) << -0.5f, 0.75f, -0.5f, 0.75f).finished());
  MatrixRef gradInputRef(gradInput);
  clamp.backward(input, output, gradOutput, &gradInputRef, true);
  EXPECT_EQ(gradInput, (MatrixF(1, 4) << 1.0f, 1.0f, 0.0f, 0.0f).finished());
  EXPECT_THROW(Clamp(1.0f, -1.0f), Error);
}

TEST(NnLayers, DropoutIsInvertedSeededAndOffInEval) {
  const float p = 0.1f;
  Dropout dropout(p, 11);
  const MatrixF input = MatrixF::Constant(400, 250, 2.0f);
  MatrixF output(400, 250);
  dropout.forward(input, output, Mode::Train);
  const double dropped = (output.array() == 0.0f).cast<double>().mean();
  EXPECT_NEAR(dropped, p, 0.005);  // 1e5 Bernoulli draws: sd 0.001
  EXPECT_TRUE(((output.array() == 0.0f) || (output.array() == 2.0f / (1.0f - p))).all());

  // backward multiplies by the same mask and scale
  MatrixF gradOutput = MatrixF::Ones(400, 250), gradInput(400, 250);
  MatrixRef gradInputRef(gradInput);
  dropout.backward(input, output, gradOutput, &gradInputRef, true);
  EXPECT_TRUE(gradInput.isApprox(output / 2.0f));

  MatrixF next(400, 250);
  dropout.forward(input, next, Mode::Train);
  EXPECT_NE(next, output) << "each training forward draws a new mask";
  EXPECT_NEAR((next.array() == 0.0f).cast<double>().mean(), p, 0.005);

  Dropout sameSeed(p, 11);
  MatrixF again(400, 250);
  sameSeed.forward(input, again, Mode::Train);
  EXPECT_EQ(again, output);

  dropout.forward(input, output, Mode::Eval);
  EXPECT_EQ(output, input);
  EXPECT_THROW(Dropout(1.0f, 0), Error);
}

TEST(NnLayers, DropoutMaskSlicesAgreeWithTheWholeMask) {
  DropoutMask mask(0.3f, 21);
  std::vector<float> whole(1001), slices(1001);
  mask.fill(0, 1001, whole.data());
  // slices starting on either half of a pair, of odd and even lengths, as threads and row chunks cut it
  for (std::ptrdiff_t begin : {0, 1, 7, 256, 999}) {
    for (std::ptrdiff_t length : {1, 2, 5, 300}) {
      const std::ptrdiff_t count = std::min<std::ptrdiff_t>(length, 1001 - begin);
      mask.fill(static_cast<std::uint64_t>(begin), count, slices.data() + begin);
      for (std::ptrdiff_t i = begin; i < begin + count; ++i) ASSERT_EQ(slices[i], whole[i]) << begin << "+" << length;
    }
  }
  mask.advance(1001);
  mask.fill(0, 1001, slices.data());
  EXPECT_NE(slices, whole) << "the next pass draws a new mask";
}

// Mlp fuses ReLU -> Dropout into the Linear; the result must be the separate layers' bit for bit, with
// the threaded passes (600 x 300 entries) and on one thread.
TEST(NnMlp, FusedReluDropoutMatchesSeparateLayers) {
  const std::uint64_t seed = 12;
  std::mt19937_64 data(13);
  const MatrixF input = uniformMatrix(600, 4, data);
  const MatrixF gradOutput = uniformMatrix(600, 3, data);
  std::vector<MatrixF> twoThreadGradients;
  for (int threads : {2, 1}) {
    openblas_set_num_threads(threads);
    std::mt19937_64 rng(seed);  // consumed in Mlp's order: first layer, dropout seed, second layer
    Linear first(4, 300, rng);
    first.fuseActivation(Activation::Relu);
    Dropout dropout(0.2f, rng());
    Linear second(300, 3, rng);
    Mlp fused(4, seed);
    fused.linear(300).relu().dropout(0.2f).linear(3);
    EXPECT_EQ(fused.describe(), "Linear(4, 300)+ReLU+Dropout(0.2) -> Linear(300, 3)");
    for (int pass = 0; pass < 2; ++pass) {  // the second pass draws the next mask on both sides
      MatrixF hidden(600, 300), dropped(600, 300), output(600, 3);
      first.forward(input, hidden, Mode::Train);
      dropout.forward(hidden, dropped, Mode::Train);
      second.forward(dropped, output, Mode::Train);
      ASSERT_EQ(MatrixF(fused.forward(input, Mode::Train)), output) << threads << " threads, pass " << pass;

      MatrixF gradOut = gradOutput, gradDropped(600, 300), gradHidden(600, 300);
      MatrixRef gradDroppedRef(gradDropped), gradHiddenRef(gradHidden);
      second.backward(dropped, output, gradOut, &gradDroppedRef, true);
      dropout.backward(hidden, dropped, gradDropped, &gradHiddenRef, true);
      first.backward(input, hidden, gradHidden, nullptr, true);
      fused.backward(gradOutput);
      const std::vector<Parameter*> expected = {&first.weight(), &first.bias(), &second.weight(), &second.bias()};
      for (std::size_t i = 0; i < expected.size(); ++i) {
        ASSERT_EQ(fused.parameters()[i]->grad, expected[i]->grad) << "parameter " << i << ", " << threads << " threads";
        if (threads == 2) twoThreadGradients.push_back(expected[i]->grad);
        // every product and pass is ours, summed in an order that does not depend on the thread count
        if (threads == 1) {
          ASSERT_EQ(expected[i]->grad, twoThreadGradients[pass * expected.size() + i]) << "threads change bits";
        }
      }
    }
  }
  openblas_set_num_threads(2);
}

TEST(NnLayers, LinearInitIsTorchUniform) {
  std::mt19937_64 rng(5);
  Linear linear(16, 300, rng);
  const float bound = 0.25f;
  EXPECT_LE(linear.weight().value.cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(linear.weight().value.cwiseAbs().maxCoeff(), 0.99f * bound);
  EXPECT_LE(linear.bias().value.cwiseAbs().maxCoeff(), bound);
  EXPECT_NEAR(linear.weight().value.mean(), 0.0f, 0.01f);
  EXPECT_EQ(linear.bias().value.rows(), 1);
}

TEST(NnLosses, HuberAndMseGradients) {
  std::mt19937_64 rng(6);
  const float delta = 0.5f;
  // differences on both sides of delta, none close to the switch
  MatrixF prediction = inputsAwayFrom(7, 3, {-delta, delta}, 4 * kStep, rng);
  const MatrixF target = MatrixF::Zero(7, 3);
  MatrixF gradient(7, 3);

  huberLoss(prediction, target, delta, gradient);
  expectGradientMatches(
      gradient, numericGradient(prediction, [&] { return double(huberLoss(prediction, target, delta)); }), "Huber");
  mseLoss(prediction, target, gradient);
  expectGradientMatches(gradient, numericGradient(prediction, [&] { return double(mseLoss(prediction, target)); }),
                        "MSE");

  MatrixF p(1, 2), t(1, 2);
  p << 0.2f, 3.0f;
  t << 0.0f, 0.0f;
  EXPECT_FLOAT_EQ(huberLoss(p, t, 1.0f), (0.5f * 0.04f + (3.0f - 0.5f)) / 2.0f);
  EXPECT_FLOAT_EQ(mseLoss(p, t), (0.04f + 9.0f) / 2.0f);
  EXPECT_THROW(mseLoss(p, MatrixF::Zero(2, 2)), Error);
}

Mlp smoothNetwork(std::uint64_t seed) {
  Mlp net(4, seed);
  net.linear(8).tanh().dropout(0.3f).linear(6).tanh().linear(3).tanh().linear(2);
  return net;
}

TEST(NnMlp, WholeNetworkParameterAndInputGradients) {
  Mlp net = smoothNetwork(9);
  EXPECT_EQ(net.describe(),
            "Linear(4, 8)+Tanh -> Dropout(0.3) -> Linear(8, 6)+Tanh -> Linear(6, 3)+Tanh -> Linear(3, 2)");
  std::mt19937_64 rng(10);
  MatrixF input = uniformMatrix(5, 4, rng);
  const MatrixF projection = uniformMatrix(5, 2, rng);
  auto probe = [&] { return projected(MatrixF(net.forward(input, Mode::Eval)), projection); };
  probe();
  net.backward(projection, Gradients::ParametersAndInput);
  const MatrixF inputGradient = net.inputGradient();
  std::vector<MatrixF> analytic;
  for (Parameter* parameter : net.parameters()) analytic.push_back(parameter->grad);

  expectGradientMatches(inputGradient, numericGradient(input, probe), "Mlp dInput");
  for (std::size_t i = 0; i < analytic.size(); ++i) {
    expectGradientMatches(analytic[i], numericGradient(net.parameters()[i]->value, probe),
                          "Mlp parameter " + std::to_string(i));
  }
}

TEST(NnMlp, InputOnlyBackwardLeavesParameterGradientsAlone) {
  Mlp net = smoothNetwork(12);
  const MatrixF input = MatrixF::Constant(3, 4, 0.3f);
  net.forward(input, Mode::Eval);
  net.backward(MatrixF::Ones(3, 2), Gradients::Parameters);
  const MatrixF before = net.parameters()[0]->grad;
  net.forward(input * 2.0f, Mode::Eval);
  net.backward(MatrixF::Ones(3, 2), Gradients::Input);
  EXPECT_EQ(net.parameters()[0]->grad, before);
  EXPECT_EQ(net.inputGradient().rows(), 3);
  net.backward(Gradients::Parameters);
  EXPECT_THROW(net.inputGradient(), Error);
}

TEST(NnMlp, FusesActivationsAndReusesBuffers) {
  Mlp net(3, 1);
  net.linear(16).relu().relu().linear(2).clamp(-1.0f, 1.0f);
  EXPECT_EQ(net.describe(), "Linear(3, 16)+ReLU -> ReLU -> Linear(16, 2) -> Clamp(-1, 1)");
  EXPECT_EQ(net.multiplyAddsPerRow(), 3 * 16 + 16 * 2);
  const float* large = net.forward(MatrixF::Ones(64, 3), Mode::Train).data();
  const float* small = net.forward(MatrixF::Ones(17, 3), Mode::Train).data();
  EXPECT_EQ(large, small) << "a smaller batch must reuse the buffers";
  EXPECT_EQ(net.outputGradient().rows(), 17);
  EXPECT_THROW(net.forward(MatrixF::Ones(2, 4), Mode::Eval), Error);
}

TEST(NnMlp, CopySoftUpdateSaveAndLoad) {
  Mlp a = smoothNetwork(1), b = smoothNetwork(2);
  const MatrixF aWeight = a.parameters()[0]->value, bWeight = b.parameters()[0]->value;
  b.softUpdateFrom(a, 0.25f);
  EXPECT_TRUE(b.parameters()[0]->value.isApprox(0.25f * aWeight + 0.75f * bWeight));
  b.copyParametersFrom(a);
  for (std::size_t i = 0; i < a.parameters().size(); ++i) EXPECT_EQ(b.parameters()[i]->value, a.parameters()[i]->value);

  ModelState state;
  a.saveParameters(state, "actor/");
  EXPECT_EQ(state.arrays.size(), 8u);
  EXPECT_EQ(state.array("actor/layer0/weight").rows(), 8);  // out x in, as PyTorch
  EXPECT_EQ(state.array("actor/layer0/weight").cols(), 4);
  EXPECT_EQ(state.array("actor/layer3/bias").cols(), 2);
  Mlp c = smoothNetwork(3);
  c.loadParameters(state, "actor/");
  const MatrixF input = MatrixF::Constant(2, 4, 0.5f);
  EXPECT_EQ(MatrixF(c.forward(input, Mode::Eval)), MatrixF(a.forward(input, Mode::Eval)));

  Mlp other(4, 0);
  other.linear(5).linear(2);
  EXPECT_THROW(other.copyParametersFrom(a), Error);
  EXPECT_THROW(other.loadParameters(state, "actor/"), Error);
  EXPECT_THROW(c.loadParameters(state, "critic/"), Error);
}

TEST(NnAdam, FirstStepMovesByLearningRateTimesSign) {
  Parameter parameter{"weight", MatrixF::Zero(1, 3), MatrixF(1, 3)};
  parameter.grad << 0.5f, -2.0f, 1e-3f;
  Adam adam({&parameter}, AdamOptions{0.01f});
  adam.step();
  // with bias correction the first step is lr * g / (|g| + eps')
  EXPECT_NEAR(parameter.value(0), -0.01f, 1e-7f);
  EXPECT_NEAR(parameter.value(1), 0.01f, 1e-7f);
  EXPECT_NEAR(parameter.value(2), -0.01f, 1e-6f);
  EXPECT_EQ(adam.steps(), 1);
}

}  // namespace
}  // namespace corimp::nn
