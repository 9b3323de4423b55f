#include "corimp/rl/td3_bc.h"

#include <optional>
#include <sstream>
#include <string>

#include "corimp/data/error.h"
#include "corimp/nn/loss.h"
#include "corimp/nn/parallel_pair.h"
#include "offline_networks.h"
#include "saved_parts.h"

namespace corimp {

using offline::adamWith;
using offline::concat;

namespace {

nn::Mlp criticNetwork(int stateDim, int actionDim, int hidden, std::uint64_t seed) {
  return offline::twoHiddenLayers(stateDim + actionDim, hidden, 1, seed);
}

// The shape of DeterministicActor's network, for the target actor.
nn::Mlp actorNetwork(int stateDim, int actionDim, int hidden, std::uint64_t seed) {
  nn::Mlp net = offline::twoHiddenLayers(stateDim, hidden, actionDim, seed);
  net.tanh();
  return net;
}

}  // namespace

Td3Bc::Td3Bc(int stateDim, int actionDim, int batchSize, Td3BcConfig config, std::uint64_t seed,
             StateNormalizer normalizer)
    : config_(config),
      stateDim_(stateDim),
      actionDim_(actionDim),
      actor_(stateDim, actionDim, {config.hidden, config.hidden}, seed),
      policy_(actor_, std::move(normalizer)),
      actorTarget_(actorNetwork(stateDim, actionDim, config.hidden, seed)),  // weights copied below
      critic1_(criticNetwork(stateDim, actionDim, config.hidden, seed + 1)),
      critic2_(criticNetwork(stateDim, actionDim, config.hidden, seed + 2)),
      critic1Target_(criticNetwork(stateDim, actionDim, config.hidden, seed)),
      critic2Target_(criticNetwork(stateDim, actionDim, config.hidden, seed)),
      actorOptimizer_(actor_.network().parameters(), adamWith(config.actor_lr)),
      criticOptimizer_(concat(critic1_.parameters(), critic2_.parameters()), adamWith(config.critic_lr)),
      rng_(seed + 3),
      noise_(batchSize, actionDim),
      stateAction_(batchSize, stateDim + actionDim),
      nextStateAction_(batchSize, stateDim + actionDim),
      stateActorAction_(batchSize, stateDim + actionDim),
      target_(batchSize, 1) {
  if (stateDim < 1 || actionDim < 1 || batchSize < 1) {
    throw Error("Td3Bc: state dim, action dim and batch size must be positive, got " + std::to_string(stateDim) + ", " +
                std::to_string(actionDim) + ", " + std::to_string(batchSize));
  }
  if (config.policy_freq < 1) throw Error("Td3Bc: policy_freq must be >= 1, got " + std::to_string(config.policy_freq));
  // every target starts as a copy of its network
  actorTarget_.copyParametersFrom(actor_.network());
  critic1Target_.copyParametersFrom(critic1_);
  critic2Target_.copyParametersFrom(critic2_);
}

void Td3Bc::update(const TransitionBatch& batch) {
  for (Eigen::Index i = 0; i < noise_.size(); ++i) noise_.data()[i] = normal_(rng_);
  update(batch, noise_);
}

Td3BcLosses Td3Bc::update(const TransitionBatch& batch, const MatrixF& standardNormalNoise) {
  if (batch.rows() != noise_.rows() || standardNormalNoise.rows() != noise_.rows()) {
    throw Error("Td3Bc::update: batch has " + std::to_string(batch.rows()) + " rows, the learner was built for " +
                std::to_string(noise_.rows()));
  }
  ++iterations_;
  Td3BcLosses losses;
  criticStep(batch, standardNormalNoise, losses);
  // Delayed policy updates: the actor and all targets move once per policy_freq critic steps.
  if (iterations_ % config_.policy_freq == 0) actorStep(batch, losses);
  last_.critic_loss = losses.critic_loss;
  if (losses.actor_updated) last_ = losses;
  return losses;
}

std::vector<std::pair<std::string, double>> Td3Bc::lastMetrics() const {
  return {{"critic_loss", last_.critic_loss}, {"actor_loss", last_.actor_loss}, {"lambda", last_.lambda}};
}

// y = r + γ (1 - d) min_i Q'_i(s', clip(π'(s') + clip(σ ε, -c, c), -1, 1));
// L = MSE(Q1(s, a), y) + MSE(Q2(s, a), y), one Adam step over both critics.
void Td3Bc::criticStep(const TransitionBatch& batch, const MatrixF& noise, Td3BcLosses& losses) {
  const float c = config_.noise_clip;
  nextStateAction_.leftCols(stateDim_) = batch.next_states;
  nextStateAction_.rightCols(actionDim_) = (actorTarget_.forward(batch.next_states, nn::Mode::Eval).array() +
                                            (noise.array() * config_.policy_noise).cwiseMax(-c).cwiseMin(c))
                                               .cwiseMax(-1.0f)
                                               .cwiseMin(1.0f)
                                               .matrix();
  // The two critics (and their targets) are independent until the optimiser step: one per core when
  // there are two (nn::runPair), with the same bits as one after the other.
  nn::Mlp* const targets[2] = {&critic1Target_, &critic2Target_};
  std::optional<Eigen::Map<const MatrixF>> qNext[2];
  nn::runPair([&](int i) { qNext[i].emplace(targets[i]->forward(nextStateAction_, nn::Mode::Eval)); });
  target_ =
      (batch.rewards.array() + config_.discount * (1.0f - batch.dones.array()) * qNext[0]->cwiseMin(*qNext[1]).array())
          .matrix();

  stateAction_.leftCols(stateDim_) = batch.states;
  stateAction_.rightCols(actionDim_) = batch.actions;
  nn::Mlp* const critics[2] = {&critic1_, &critic2_};
  float criticLoss[2];
  nn::runPair([&](int i) {
    const auto q = critics[i]->forward(stateAction_, nn::Mode::Train);
    criticLoss[i] = nn::mseLoss(q, target_, critics[i]->outputGradient());
    critics[i]->backward(nn::Gradients::Parameters);
  });
  losses.critic_loss = criticLoss[0] + criticLoss[1];
  criticOptimizer_.step();
}

// π = π(s), Q = Q1(s, π), λ = α / mean|Q| (a constant of the step), L = -λ mean(Q) + MSE(π, a);
// then the Polyak updates of every target.
void Td3Bc::actorStep(const TransitionBatch& batch, Td3BcLosses& losses) {
  const auto rows = static_cast<float>(batch.states.rows());
  nn::Mlp& actor = actor_.network();
  const auto pi = actor.forward(batch.states, nn::Mode::Train);
  stateActorAction_.leftCols(stateDim_) = batch.states;
  stateActorAction_.rightCols(actionDim_) = pi;
  const auto q = critic1_.forward(stateActorAction_, nn::Mode::Train);
  const float lambda = config_.alpha / q.cwiseAbs().mean();
  losses.lambda = lambda;
  losses.actor_loss = -lambda * q.mean() + nn::mseLoss(pi, batch.actions);
  losses.actor_updated = true;

  // dL/dπ = -λ/B · dQ1/dπ (through the critic, whose own gradients are not wanted) + 2 (π - a) / (B·A).
  critic1_.outputGradient().setConstant(-lambda / rows);
  critic1_.backward(nn::Gradients::Input);
  actor.outputGradient() =
      critic1_.inputGradient().rightCols(actionDim_) + (pi - batch.actions) * (2.0f / (rows * actionDim_));
  actor.backward(nn::Gradients::Parameters);
  actorOptimizer_.step();

  critic1Target_.softUpdateFrom(critic1_, config_.tau);
  critic2Target_.softUpdateFrom(critic2_, config_.tau);
  actorTarget_.softUpdateFrom(actor, config_.tau);
}

template <class Self, class Visit>
void Td3Bc::forEachNetwork(Self& self, Visit&& visit) {
  visit("actor/", self.actor_.network());
  visit("actor_target/", self.actorTarget_);
  visit("critic1/", self.critic1_);
  visit("critic2/", self.critic2_);
  visit("critic1_target/", self.critic1Target_);
  visit("critic2_target/", self.critic2Target_);
}

template <class Self, class Visit>
void Td3Bc::forEachOptimizer(Self& self, Visit&& visit) {
  visit("actor_optimizer/", self.actorOptimizer_);
  visit("critic_optimizer/", self.criticOptimizer_);
}

void Td3Bc::saveNetworks(ModelState& state) const { forEachNetwork(*this, saved_parts::Save{state}); }

void Td3Bc::loadNetworks(const ModelState& state) { forEachNetwork(*this, saved_parts::Load{state}); }

void Td3Bc::saveCheckpoint(ModelState& state) const {
  saveNetworks(state);
  forEachOptimizer(*this, saved_parts::Save{state});
  state.setNumber("td3bc/iterations", static_cast<double>(iterations_));
  std::ostringstream rng;
  rng << rng_ << ' ' << normal_;
  state.attributes["td3bc/noise_rng"] = rng.str();
  // the last actor step's losses: a resumed run whose remaining updates hold no actor step reports them too
  state.setNumber("td3bc/last_actor_loss", last_.actor_loss);
  state.setNumber("td3bc/last_lambda", last_.lambda);
}

void Td3Bc::loadCheckpoint(const ModelState& state) {
  loadNetworks(state);
  forEachOptimizer(*this, saved_parts::Load{state});
  iterations_ = static_cast<std::int64_t>(state.number("td3bc/iterations"));
  // the noise generator continues where it stopped, so a resumed run equals an uninterrupted one
  std::istringstream rng(state.attribute("td3bc/noise_rng"));
  rng >> rng_ >> normal_;
  if (!rng) throw Error("model: attribute 'td3bc/noise_rng' is not a saved random state");
  if (state.attributes.count("td3bc/last_actor_loss")) {  // checkpoints from before they were kept start at 0
    last_.actor_loss = static_cast<float>(state.number("td3bc/last_actor_loss"));
    last_.lambda = static_cast<float>(state.number("td3bc/last_lambda"));
  }
}

}  // namespace corimp
