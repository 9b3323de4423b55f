#include "corimp/rl/iql.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "corimp/data/error.h"
#include "corimp/nn/loss.h"
#include "corimp/nn/parallel_pair.h"
#include "offline_networks.h"
#include "saved_parts.h"

namespace corimp {

using offline::adamWith;
using offline::concat;
using offline::twoHiddenLayers;

Iql::Iql(int stateDim, int actionDim, int batchSize, IqlConfig config, std::uint64_t seed, StateNormalizer normalizer)
    : config_(config),
      stateDim_(stateDim),
      actionDim_(actionDim),
      actor_(stateDim, actionDim, {config.hidden, config.hidden}, seed),
      policy_(actor_, std::move(normalizer)),
      logStd_{"log_std", MatrixF::Zero(1, actionDim), MatrixF::Zero(1, actionDim)},
      q1_(twoHiddenLayers(stateDim + actionDim, config.hidden, 1, seed + 1)),
      q2_(twoHiddenLayers(stateDim + actionDim, config.hidden, 1, seed + 2)),
      q1Target_(twoHiddenLayers(stateDim + actionDim, config.hidden, 1, seed)),  // weights copied below
      q2Target_(twoHiddenLayers(stateDim + actionDim, config.hidden, 1, seed)),
      value_(twoHiddenLayers(stateDim, config.hidden, 1, seed + 3)),
      actorOptimizer_(actorParameters(), adamWith(config.actor_lr)),
      qOptimizer_(concat(q1_.parameters(), q2_.parameters()), adamWith(config.critic_lr)),
      valueOptimizer_(value_.parameters(), adamWith(config.value_lr)),
      stateAction_(batchSize, stateDim + actionDim),
      nextValue_(batchSize, 1),
      advantage_(batchSize, 1),
      target_(batchSize, 1),
      weights_(batchSize, 1),
      inverseVariance_(1, actionDim) {
  if (stateDim < 1 || actionDim < 1 || batchSize < 1) {
    throw Error("Iql: state dim, action dim and batch size must be positive, got " + std::to_string(stateDim) + ", " +
                std::to_string(actionDim) + ", " + std::to_string(batchSize));
  }
  if (config.max_steps < 1) throw Error("Iql: max_steps must be >= 1, got " + std::to_string(config.max_steps));
  q1Target_.copyParametersFrom(q1_);
  q2Target_.copyParametersFrom(q2_);
}

std::vector<nn::Parameter*> Iql::actorParameters() {
  std::vector<nn::Parameter*> parameters = actor_.network().parameters();
  if (!config_.deterministic_actor) parameters.push_back(&logStd_);
  return parameters;
}

void Iql::update(const TransitionBatch& batch) {
  if (batch.rows() != stateAction_.rows()) {
    throw Error("Iql::update: batch has " + std::to_string(batch.rows()) + " rows, the learner was built for " +
                std::to_string(stateAction_.rows()));
  }
  IqlLosses losses;
  // V(s') is taken before V moves, as CORL does; the actor then uses the advantage of the V step,
  // i.e. also the V before its update, and the target Q.
  nextValue_ = value_.forward(batch.next_states, nn::Mode::Eval);
  stateAction_.leftCols(stateDim_) = batch.states;
  stateAction_.rightCols(actionDim_) = batch.actions;
  // V and then the actor on one core, the two Q networks on the other (nn::runPair): the halves share
  // only their inputs, and the Q targets V reads move after both have finished.
  nn::runPair([&](int half) {
    if (half == 0) {
      valueStep(batch, losses);
      actorStep(batch, losses);
    } else {
      qStep(batch, losses);
    }
  });
  q1Target_.softUpdateFrom(q1_, config_.tau);
  q2Target_.softUpdateFrom(q2_, config_.tau);
  ++iterations_;
  last_ = losses;
}

std::vector<std::pair<std::string, double>> Iql::lastMetrics() const {
  return {{"value_loss", last_.value_loss},
          {"q_loss", last_.q_loss},
          {"actor_loss", last_.actor_loss},
          {"actor_lr", last_.actor_lr}};
}

// A = min(Q1', Q2')(s, a) - V(s); L_V = mean(|τ - 1[A < 0]| A²).
void Iql::valueStep(const TransitionBatch& batch, IqlLosses& losses) {
  const auto q1 = q1Target_.forward(stateAction_, nn::Mode::Eval);
  const auto q2 = q2Target_.forward(stateAction_, nn::Mode::Eval);
  const auto v = value_.forward(batch.states, nn::Mode::Train);
  advantage_ = q1.cwiseMin(q2) - v;
  const auto u = advantage_.array();
  const float tau = config_.expectile;
  const auto weight = (u < 0.0f).cast<float>() * (1.0f - 2.0f * tau) + tau;  // |τ - 1[A < 0]|
  losses.value_loss = (weight * u.square()).mean();
  value_.outputGradient() = (weight * u * (-2.0f / static_cast<float>(u.rows()))).matrix();
  value_.backward(nn::Gradients::Parameters);
  valueOptimizer_.step();
}

// y = r + γ (1 - d) V(s'); L_Q = (MSE(Q1(s, a), y) + MSE(Q2(s, a), y)) / 2 (update() then moves Q').
void Iql::qStep(const TransitionBatch& batch, IqlLosses& losses) {
  target_ = (batch.rewards.array() + config_.discount * (1.0f - batch.dones.array()) * nextValue_.array()).matrix();
  losses.q_loss = 0.0f;
  for (nn::Mlp* q : {&q1_, &q2_}) {
    const auto prediction = q->forward(stateAction_, nn::Mode::Train);
    auto gradient = q->outputGradient();
    losses.q_loss += 0.5f * nn::mseLoss(prediction, target_, gradient);
    gradient *= 0.5f;
    q->backward(nn::Gradients::Parameters);
  }
  qOptimizer_.step();
}

// w = min(exp(β A), max); L_π = mean(w · bc) with bc = -Σ_j log N(a_j; μ_j(s), σ_j) (Gaussian) or
// Σ_j (π_j(s) - a_j)² (deterministic). The actor's learning rate follows torch's CosineAnnealingLR
// (T_max = max_steps, η_min = 0), stepped after every actor update.
void Iql::actorStep(const TransitionBatch& batch, IqlLosses& losses) {
  const auto rows = static_cast<float>(batch.states.rows());
  weights_ = (advantage_.array() * config_.beta).exp().cwiseMin(config_.exp_adv_max).matrix();
  const double progress = static_cast<double>(actorOptimizer_.steps()) / static_cast<double>(config_.max_steps);
  losses.actor_lr = static_cast<float>(config_.actor_lr * (1.0 + std::cos(M_PI * progress)) / 2.0);
  actorOptimizer_.setLearningRate(losses.actor_lr);

  nn::Mlp& actor = actor_.network();
  const auto mean = actor.forward(batch.states, nn::Mode::Train);
  auto gradMean = actor.outputGradient();
  gradMean = mean - batch.actions;  // the residual μ - a, scaled below
  const auto w = weights_.col(0).array();
  if (config_.deterministic_actor) {
    losses.actor_loss = (w * gradMean.array().square().rowwise().sum()).mean();
    scaleRows(gradMean, 2.0f / rows);
  } else {
    // bc = Σ_j (a_j - μ_j)² / (2 σ_j²) + log σ_j + log √(2π), σ = exp(clamp(log_std))
    float logNormaliser = 0.5f * static_cast<float>(actionDim_) * std::log(2.0f * static_cast<float>(M_PI));
    for (Eigen::Index j = 0; j < actionDim_; ++j) {
      const float logStd = std::clamp(logStd_.value(0, j), config_.log_std_min, config_.log_std_max);
      inverseVariance_(0, j) = std::exp(-2.0f * logStd);
      logNormaliser += logStd;
    }
    const auto scaledSquares = gradMean.array().square().rowwise() * inverseVariance_.row(0).array();
    losses.actor_loss = (w * (0.5f * scaledSquares.rowwise().sum() + logNormaliser)).mean();
    // dL/d log σ_j = mean_b w_b (1 - (a_bj - μ_bj)² / σ_j²), zero where the clamp is active (torch.clamp)
    for (Eigen::Index j = 0; j < actionDim_; ++j) {
      const float raw = logStd_.value(0, j);
      const bool clamped = raw < config_.log_std_min || raw > config_.log_std_max;
      logStd_.grad(0, j) = clamped ? 0.0f : (w * (1.0f - scaledSquares.col(j))).sum() / rows;
    }
    // dL/dμ = w (μ - a) / (B σ²)
    gradMean.array().rowwise() *= inverseVariance_.row(0).array();
    scaleRows(gradMean, 1.0f / rows);
  }
  actor.backward(nn::Gradients::Parameters);
  actorOptimizer_.step();
}

// rows b of `gradient` *= w_b * factor (a loop: Eigen's colwise product with an expression would
// evaluate it into a temporary every update)
void Iql::scaleRows(Eigen::Map<MatrixF>& gradient, float factor) const {
  for (Eigen::Index b = 0; b < gradient.rows(); ++b) gradient.row(b) *= weights_(b, 0) * factor;
}

template <class Self, class Visit>
void Iql::forEachNetwork(Self& self, Visit&& visit) {
  visit("actor/", self.actor_.network());
  visit("q1/", self.q1_);
  visit("q2/", self.q2_);
  visit("q1_target/", self.q1Target_);
  visit("q2_target/", self.q2Target_);
  visit("value/", self.value_);
}

template <class Self, class Visit>
void Iql::forEachOptimizer(Self& self, Visit&& visit) {
  visit("actor_optimizer/", self.actorOptimizer_);
  visit("q_optimizer/", self.qOptimizer_);
  visit("value_optimizer/", self.valueOptimizer_);
}

void Iql::saveNetworks(ModelState& state) const {
  forEachNetwork(*this, saved_parts::Save{state});
  if (!config_.deterministic_actor) state.arrays["actor/log_std"] = logStd_.value;
}

void Iql::loadNetworks(const ModelState& state) {
  forEachNetwork(*this, saved_parts::Load{state});
  if (!config_.deterministic_actor) {
    const MatrixF& logStd = state.array("actor/log_std");
    if (logStd.rows() != 1 || logStd.cols() != actionDim_) {
      throw Error("model: array 'actor/log_std' is " + std::to_string(logStd.rows()) + "x" +
                  std::to_string(logStd.cols()) + ", expected 1x" + std::to_string(actionDim_));
    }
    logStd_.value = logStd;
  }
}

void Iql::saveCheckpoint(ModelState& state) const {
  saveNetworks(state);
  forEachOptimizer(*this, saved_parts::Save{state});
  state.setNumber("iql/iterations", static_cast<double>(iterations_));
  state.setNumber("iql/max_steps", static_cast<double>(config_.max_steps));
}

void Iql::loadCheckpoint(const ModelState& state) {
  loadNetworks(state);
  forEachOptimizer(*this, saved_parts::Load{state});
  iterations_ = static_cast<std::int64_t>(state.number("iql/iterations"));
  // The actor's cosine schedule is the run's: a resume that changed its length would jump the learning
  // rate back up mid-run. (Checkpoints written before the length was saved are taken as they are.)
  if (state.attributes.count("iql/max_steps") != 0) {
    const auto saved = static_cast<std::int64_t>(state.number("iql/max_steps"));
    if (saved != config_.max_steps) {
      throw Error("iql: the checkpoint's actor learning-rate schedule spans " + std::to_string(saved) +
                  " steps, this run asks for " + std::to_string(config_.max_steps) + "; resume with --steps " +
                  std::to_string(saved) + " (a cosine schedule cannot be stretched mid-run)");
    }
  }
}

}  // namespace corimp
