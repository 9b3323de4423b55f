#include "corimp/rl/tanh_gaussian_actor.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "rlkit_init.h"

namespace corimp {
namespace {

constexpr float kLog2 = 0.69314718055994531f;
constexpr float kHalfLog2Pi = 0.91893853320467274f;

nn::Mlp makeTrunk(int observationDim, const std::vector<int>& hiddenSizes, std::uint64_t seed) {
  if (hiddenSizes.empty()) throw Error("TanhGaussianActor: needs at least one hidden layer");
  nn::Mlp trunk(observationDim, seed);
  for (int width : hiddenSizes) trunk.linear(width).relu();
  return trunk;
}

nn::Mlp makeHead(int inputDim, int actionDim, std::uint64_t seed) {
  nn::Mlp head(inputDim, seed);
  head.linear(actionDim);
  return head;
}

// torch.nn.functional.softplus with its default threshold 20
float softplus(float x) { return x > 20.0f ? x : std::log1p(std::exp(x)); }
// its derivative as torch's backward computes it
float softplusDerivative(float x) { return x > 20.0f ? 1.0f : 1.0f / (1.0f + std::exp(-x)); }

}  // namespace

TanhGaussianActor::TanhGaussianActor(int observationDim, int actionDim, const std::vector<int>& hiddenSizes,
                                     std::uint64_t seed)
    : hiddenSizes_(hiddenSizes),
      trunk_(makeTrunk(observationDim, hiddenSizes, seed)),
      mean_(makeHead(hiddenSizes.back(), actionDim, seed + 1)),
      logStd_(makeHead(hiddenSizes.back(), actionDim, seed + 2)),
      actRng_(seed + 3) {
  std::mt19937_64 rng(seed);
  rlkit::initialize(trunk_, false, 0.0f, rng);
  rlkit::initialize(mean_, true, 1e-3f, rng);
  rlkit::initialize(logStd_, true, 1e-3f, rng);
}

std::unique_ptr<TanhGaussianActor> TanhGaussianActor::fromState(const ModelState& state) {
  if (state.attribute("policy_class") != "tanh_gaussian") {
    throw Error("model: policy_class is '" + state.attribute("policy_class") + "', expected 'tanh_gaussian'");
  }
  const std::vector<int> hiddenSizes = parseWidths(state.attribute("hidden_sizes"), "policy attribute hidden_sizes");
  auto actor = std::make_unique<TanhGaussianActor>(std::stoi(state.attribute("observation_dim")),
                                                   std::stoi(state.attribute("action_dim")), hiddenSizes, 0);
  actor->trunk_.loadParameters(state, "trunk/");
  actor->mean_.loadParameters(state, "mean/");
  actor->logStd_.loadParameters(state, "log_std/");
  return actor;
}

void TanhGaussianActor::forward(const Eigen::Ref<const MatrixF>& states) {
  const auto hidden = trunk_.forward(states, nn::Mode::Train);
  means_ = mean_.forward(hidden, nn::Mode::Train);
  rawLogStds_ = logStd_.forward(hidden, nn::Mode::Train);
  logStds_ = rawLogStds_.cwiseMax(kLogStdMin).cwiseMin(kLogStdMax);
  stds_ = logStds_.array().exp().matrix();
}

void TanhGaussianActor::sample(const Eigen::Ref<const MatrixF>& noise) {
  if (noise.rows() != means_.rows() || noise.cols() != means_.cols()) {
    throw Error("TanhGaussianActor::sample: noise is " + std::to_string(noise.rows()) + "x" +
                std::to_string(noise.cols()) + ", the last forward gave " + std::to_string(means_.rows()) + "x" +
                std::to_string(means_.cols()));
  }
  noise_ = noise;
  preTanh_ = (means_.array() + stds_.array() * noise_.array()).matrix();
  actions_ = preTanh_.array().tanh().matrix();
  logProbs_.resize(means_.rows());
  for (Eigen::Index r = 0; r < means_.rows(); ++r) {
    float sum = 0.0f;
    for (Eigen::Index j = 0; j < means_.cols(); ++j) {
      // torch.distributions.Normal.log_prob, then TanhNormal's correction, as rlkit computes them
      const float u = preTanh_(r, j), deviation = u - means_(r, j), std = stds_(r, j);
      const float normal = -(deviation * deviation) / (2.0f * std * std) - std::log(std) - kHalfLog2Pi;
      const float correction = -2.0f * (kLog2 - u - softplus(-2.0f * u));
      sum += normal + correction;
    }
    logProbs_(r) = sum;
  }
}

void TanhGaussianActor::backward(const Eigen::Ref<const MatrixF>& actionGradient, float logProbGradient) {
  const float g = logProbGradient;
  meanGradient_.resize(means_.rows(), means_.cols());
  logStdGradient_.resize(means_.rows(), means_.cols());
  for (Eigen::Index r = 0; r < means_.rows(); ++r) {
    for (Eigen::Index j = 0; j < means_.cols(); ++j) {
      const float u = preTanh_(r, j), a = actions_(r, j), std = stds_(r, j);
      const float deviation = u - means_(r, j), variance = std * std;
      // dLoss/du: through tanh into the action, and through log π (Gaussian term and tanh correction)
      const float gradU = actionGradient(r, j) * (1.0f - a * a) +
                          g * (-deviation / variance + 2.0f - 4.0f * softplusDerivative(-2.0f * u));
      meanGradient_(r, j) = gradU + g * deviation / variance;
      const float gradStd = gradU * noise_(r, j) + g * (deviation * deviation / (variance * std) - 1.0f / std);
      const float raw = rawLogStds_(r, j);
      // torch.clamp passes the gradient only inside [min, max]
      logStdGradient_(r, j) = (raw >= kLogStdMin && raw <= kLogStdMax) ? gradStd * std : 0.0f;
    }
  }
  mean_.backward(meanGradient_, nn::Gradients::ParametersAndInput);
  logStd_.backward(logStdGradient_, nn::Gradients::ParametersAndInput);
  trunk_.outputGradient() = mean_.inputGradient() + logStd_.inputGradient();
  trunk_.backward(nn::Gradients::Parameters);
}

std::vector<nn::Parameter*> TanhGaussianActor::parameters() const {
  std::vector<nn::Parameter*> all = trunk_.parameters();
  all.insert(all.end(), mean_.parameters().begin(), mean_.parameters().end());
  all.insert(all.end(), logStd_.parameters().begin(), logStd_.parameters().end());
  return all;
}

const VectorF& TanhGaussianActor::act(const VectorF& observation, ActionMode mode) {
  if (observation.size() != observationDim()) {
    throw Error("TanhGaussianActor::act: observation has " + std::to_string(observation.size()) +
                " entries, the policy expects " + std::to_string(observationDim()));
  }
  const Eigen::Map<const MatrixF> row(observation.data(), 1, observation.size());
  const auto hidden = trunk_.forward(row, nn::Mode::Eval);
  const auto mean = mean_.forward(hidden, nn::Mode::Eval);
  action_.resize(actionDim());
  if (mode == ActionMode::Deterministic) {
    for (int j = 0; j < actionDim(); ++j) action_(j) = std::tanh(mean(0, j));
    return action_;
  }
  const auto logStd = logStd_.forward(hidden, nn::Mode::Eval);
  for (int j = 0; j < actionDim(); ++j) {
    const float std = std::exp(std::min(std::max(logStd(0, j), kLogStdMin), kLogStdMax));
    action_(j) = std::tanh(mean(0, j) + std * standardNormal_(actRng_));
  }
  return action_;
}

std::string TanhGaussianActor::noiseState() const {
  std::ostringstream text;
  text << actRng_ << ' ' << standardNormal_;
  return text.str();
}

void TanhGaussianActor::setNoiseState(const std::string& text) {
  std::istringstream in(text);
  in >> actRng_ >> standardNormal_;
  if (!in) throw Error("model: '" + text.substr(0, 40) + "...' is not a saved random state");
}

void TanhGaussianActor::saveActor(ModelState& state) const {
  trunk_.saveParameters(state, "trunk/");
  mean_.saveParameters(state, "mean/");
  logStd_.saveParameters(state, "log_std/");
  state.attributes["policy_class"] = "tanh_gaussian";
  state.attributes["hidden_sizes"] = joinedWidths(hiddenSizes_);
  state.attributes["observation_dim"] = std::to_string(observationDim());
  state.attributes["action_dim"] = std::to_string(actionDim());
}

void TanhGaussianActor::copyParametersFrom(const TanhGaussianActor& other) {
  trunk_.copyParametersFrom(other.trunk_);
  mean_.copyParametersFrom(other.mean_);
  logStd_.copyParametersFrom(other.logStd_);
}

}  // namespace corimp
