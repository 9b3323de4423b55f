#include "corimp/rl/sac.h"

#include <cmath>
#include <sstream>

#include "corimp/data/error.h"
#include "model_state_nesting.h"
#include "rlkit_init.h"
#include "saved_parts.h"

namespace corimp {
namespace {

// rlkit ConcatMlp: Q(s, a) on the concatenation [s, a], ReLU hidden layers, one linear output.
nn::Mlp makeQNetwork(int inputDim, const std::vector<int>& hiddenSizes, std::mt19937_64& rng) {
  nn::Mlp q(inputDim, rng());
  for (int width : hiddenSizes) q.linear(width).relu();
  q.linear(1);
  rlkit::initialize(q, true, 3e-3f, rng);
  return q;
}

nn::AdamOptions adamWithRate(float learningRate) {
  nn::AdamOptions options;
  options.learning_rate = learningRate;
  return options;
}

}  // namespace

Sac::Sac(int observationDim, int actionDim, SacConfig config, std::uint64_t seed)
    : config_(std::move(config)),
      observationDim_(observationDim),
      actionDim_(actionDim),
      targetEntropy_(config_.target_entropy_set ? config_.target_entropy : -static_cast<float>(actionDim)),
      actor_(observationDim, actionDim, config_.hidden_sizes, seed),
      qf1_(1, 0),
      qf2_(1, 0),
      targetQf1_(1, 0),
      targetQf2_(1, 0),
      logAlpha_{"log_alpha", MatrixF::Zero(1, 1), MatrixF::Zero(1, 1)},
      alphaOptimizer_({&logAlpha_}, adamWithRate(config_.policy_lr)),
      policyOptimizer_(actor_.parameters(), adamWithRate(config_.policy_lr)),
      qf1Optimizer_({}, {}),
      qf2Optimizer_({}, {}),
      rng_(seed + 17) {
  std::mt19937_64 initRng(seed + 5);
  qf1_ = makeQNetwork(observationDim + actionDim, config_.hidden_sizes, initRng);
  qf2_ = makeQNetwork(observationDim + actionDim, config_.hidden_sizes, initRng);
  // rlkit's example builds the targets as fresh networks; starting them as copies (the SAC paper,
  // most re-implementations) avoids bootstrapping from unrelated random functions early on.
  targetQf1_ = makeQNetwork(observationDim + actionDim, config_.hidden_sizes, initRng);
  targetQf2_ = makeQNetwork(observationDim + actionDim, config_.hidden_sizes, initRng);
  targetQf1_.copyParametersFrom(qf1_);
  targetQf2_.copyParametersFrom(qf2_);
  qf1Optimizer_ = nn::Adam(qf1_.parameters(), adamWithRate(config_.qf_lr));
  qf2Optimizer_ = nn::Adam(qf2_.parameters(), adamWithRate(config_.qf_lr));
}

void Sac::update(const TransitionBatch& batch) {
  noise_.resize(batch.rows(), actionDim_);
  nextNoise_.resize(batch.rows(), actionDim_);
  for (Eigen::Index k = 0; k < noise_.size(); ++k) noise_.data()[k] = standardNormal_(rng_);
  for (Eigen::Index k = 0; k < nextNoise_.size(); ++k) nextNoise_.data()[k] = standardNormal_(rng_);
  update(batch, noise_, nextNoise_);
}

void Sac::update(const TransitionBatch& batch, const MatrixF& noise, const MatrixF& nextNoise) {
  const Eigen::Index rows = batch.rows();
  if (batch.states.cols() != observationDim_ || batch.actions.cols() != actionDim_ || noise.rows() != rows ||
      nextNoise.rows() != rows) {
    throw Error("Sac::update: batch is " + std::to_string(rows) + " rows of state dim " +
                std::to_string(batch.states.cols()) + " / action dim " + std::to_string(batch.actions.cols()) +
                " with " + std::to_string(noise.rows()) + " noise rows; the agent has dims " +
                std::to_string(observationDim_) + " / " + std::to_string(actionDim_));
  }
  stateAction_.resize(rows, observationDim_ + actionDim_);
  nextStateAction_.resize(rows, observationDim_ + actionDim_);
  q1Gradient_.resize(rows, 1);
  q2Gradient_.resize(rows, 1);
  qTarget_.resize(rows);

  const float alpha = policyAndAlphaLoss(batch, noise);
  qLosses(batch, nextNoise, alpha);

  if (config_.use_automatic_entropy_tuning) alphaOptimizer_.step();
  policyOptimizer_.step();
  qf1Optimizer_.step();
  qf2Optimizer_.step();
  ++updates_;
  if (updates_ % config_.target_update_period == 0) {
    targetQf1_.softUpdateFrom(qf1_, config_.soft_target_tau);
    targetQf2_.softUpdateFrom(qf2_, config_.soft_target_tau);
  }
}

float Sac::policyAndAlphaLoss(const TransitionBatch& batch, const MatrixF& noise) {
  const Eigen::Index rows = batch.rows();
  const float inverseRows = 1.0f / static_cast<float>(rows);

  // ã, log π ~ π(·|s)
  actor_.forward(batch.states);
  actor_.sample(noise);
  const VectorF& logPi = actor_.logProbs();
  metrics_.mean_log_pi = logPi.mean();

  // L_α = -mean(log α · (log π + H̄)); α enters the other losses as it was before this step
  float alpha = 1.0f;
  if (config_.use_automatic_entropy_tuning) {
    const float meanEntropyError = metrics_.mean_log_pi + targetEntropy_;
    metrics_.alpha_loss = -logAlpha_.value(0, 0) * meanEntropyError;
    logAlpha_.grad(0, 0) = -meanEntropyError;
    alpha = std::exp(logAlpha_.value(0, 0));
  }
  metrics_.alpha = alpha;

  // L_π = mean(α log π - min(Q1, Q2)(s, ã)); torch.min sends the gradient to the smaller (half each on ties)
  stateAction_.leftCols(observationDim_) = batch.states;
  stateAction_.rightCols(actionDim_) = actor_.actions();
  const auto q1 = qf1_.forward(stateAction_, nn::Mode::Train);
  const auto q2 = qf2_.forward(stateAction_, nn::Mode::Train);
  double loss = 0.0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const float a = q1(r, 0), b = q2(r, 0);
    q1Gradient_(r, 0) = a < b ? -inverseRows : (a == b ? -0.5f * inverseRows : 0.0f);
    q2Gradient_(r, 0) = b < a ? -inverseRows : (a == b ? -0.5f * inverseRows : 0.0f);
    loss += alpha * logPi(r) - std::min(a, b);
  }
  metrics_.policy_loss = static_cast<float>(loss / static_cast<double>(rows));
  qf1_.backward(q1Gradient_, nn::Gradients::Input);
  qf2_.backward(q2Gradient_, nn::Gradients::Input);
  actionGradient_ = qf1_.inputGradient().rightCols(actionDim_) + qf2_.inputGradient().rightCols(actionDim_);
  actor_.backward(actionGradient_, alpha * inverseRows);
  return alpha;
}

void Sac::qLosses(const TransitionBatch& batch, const MatrixF& nextNoise, float alpha) {
  const Eigen::Index rows = batch.rows();
  const float inverseRows = 1.0f / static_cast<float>(rows);

  // y = r_scale r + (1 - d) γ (min(Q1', Q2')(s', ã') - α log π'), ã' ~ π(·|s'), no gradient
  actor_.forward(batch.next_states);
  actor_.sample(nextNoise);
  nextStateAction_.leftCols(observationDim_) = batch.next_states;
  nextStateAction_.rightCols(actionDim_) = actor_.actions();
  const auto target1 = targetQf1_.forward(nextStateAction_, nn::Mode::Eval);
  const auto target2 = targetQf2_.forward(nextStateAction_, nn::Mode::Eval);
  const VectorF& nextLogPi = actor_.logProbs();
  for (Eigen::Index r = 0; r < rows; ++r) {
    const float softValue = std::min(target1(r, 0), target2(r, 0)) - alpha * nextLogPi(r);
    qTarget_(r) = config_.reward_scale * batch.rewards(r) + (1.0f - batch.dones(r)) * config_.discount * softValue;
  }

  // L_Qi = mean((Qi(s, a) - y)²)
  stateAction_.leftCols(observationDim_) = batch.states;
  stateAction_.rightCols(actionDim_) = batch.actions;
  auto criticStep = [&](nn::Mlp& q, MatrixF& gradient) {
    const auto prediction = q.forward(stateAction_, nn::Mode::Train);
    double loss = 0.0, sum = 0.0;
    for (Eigen::Index r = 0; r < rows; ++r) {
      const float error = prediction(r, 0) - qTarget_(r);
      loss += static_cast<double>(error) * error;
      sum += prediction(r, 0);
      gradient(r, 0) = 2.0f * error * inverseRows;
    }
    q.backward(gradient, nn::Gradients::Parameters);
    return std::make_pair(static_cast<float>(loss / static_cast<double>(rows)),
                          static_cast<float>(sum / static_cast<double>(rows)));
  };
  const auto [loss1, meanQ1] = criticStep(qf1_, q1Gradient_);
  metrics_.qf1_loss = loss1;
  metrics_.mean_q = meanQ1;
  metrics_.qf2_loss = criticStep(qf2_, q2Gradient_).first;
}

std::vector<std::pair<std::string, double>> Sac::lastMetrics() const {
  return {{"qf1_loss", metrics_.qf1_loss},      {"qf2_loss", metrics_.qf2_loss}, {"policy_loss", metrics_.policy_loss},
          {"alpha_loss", metrics_.alpha_loss},  {"alpha", metrics_.alpha},       {"mean_q", metrics_.mean_q},
          {"mean_log_pi", metrics_.mean_log_pi}};
}

template <class Self, class Visit>
void Sac::forEachPart(Self& self, Visit&& visit) {
  visit("qf1/", self.qf1_);
  visit("qf2/", self.qf2_);
  visit("target_qf1/", self.targetQf1_);
  visit("target_qf2/", self.targetQf2_);
  visit("adam/alpha/", self.alphaOptimizer_);
  visit("adam/policy/", self.policyOptimizer_);
  visit("adam/qf1/", self.qf1Optimizer_);
  visit("adam/qf2/", self.qf2Optimizer_);
}

void Sac::saveCheckpoint(ModelState& state) const {
  ModelState actorState;
  actor_.saveActor(actorState);
  nestState(state, actorState, "actor/");
  forEachPart(*this, saved_parts::Save{state});
  state.arrays["log_alpha"] = logAlpha_.value;
  state.attributes["algorithm"] = algorithm();
  state.attributes["updates"] = std::to_string(updates_);
  std::ostringstream rng;
  rng << rng_;
  state.attributes["noise_rng"] = rng.str();
  state.attributes["actor_noise_rng"] = actor_.noiseState();
}

void Sac::loadCheckpoint(const ModelState& state) {
  if (state.attributes.count("algorithm") && state.attribute("algorithm") != algorithm()) {
    throw Error("checkpoint is for '" + state.attribute("algorithm") + "', not sac");
  }
  const auto actor = TanhGaussianActor::fromState(extractState(state, "actor/"));
  actor_.copyParametersFrom(*actor);
  forEachPart(*this, saved_parts::Load{state});
  logAlpha_.value = state.array("log_alpha");
  updates_ = std::stoll(state.attribute("updates"));
  std::istringstream rng(state.attribute("noise_rng"));
  rng >> rng_;
  standardNormal_.reset();
  // Checkpoints from before the exploration noise was kept resume with the noise the actor was built with.
  if (state.attributes.count("actor_noise_rng")) actor_.setNoiseState(state.attribute("actor_noise_rng"));
}

}  // namespace corimp
