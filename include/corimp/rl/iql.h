#pragma once
// IQL (Kostrikov, Nair & Levine 2021, "Offline Reinforcement Learning with Implicit Q-Learning"):
// V fits an upper expectile of the target Q over dataset actions, Q regresses r + γ V(s'), and the
// actor is behaviour cloning weighted by exp(β (Q - V)). Written as tinkoff-ai/CORL's
// algorithms/offline/iql.py `ImplicitQLearning.train`, so one update here is one update there.

#include <cstdint>

#include "corimp/data/model_file.h"
#include "corimp/nn/adam.h"
#include "corimp/nn/mlp.h"
#include "corimp/rl/agent.h"
#include "corimp/rl/deterministic_actor.h"
#include "corimp/rl/normalizing_policy.h"
#include "corimp/rl/replay_buffer.h"

namespace corimp {

/// \brief IQL hyper-parameters; the defaults are the paper's (and CORL's) locomotion settings.
struct IqlConfig {
  float expectile = 0.7f;      ///< τ of the asymmetric L2 loss of V (CORL's iql_tau)
  float beta = 3.0f;           ///< inverse temperature of the advantage weights
  float exp_adv_max = 100.0f;  ///< exp(β·A) is clipped here
  float actor_lr = 3e-4f;      ///< cosine-decayed to 0 over max_steps
  float critic_lr = 3e-4f;
  float value_lr = 3e-4f;
  float discount = 0.99f;            ///< γ
  float tau = 0.005f;                ///< Polyak rate of the target Q
  int hidden = 256;                  ///< width of the two hidden layers of every network
  bool deterministic_actor = false;  ///< CORL's DeterministicPolicy instead of its GaussianPolicy
  std::int64_t max_steps = 1000000;  ///< length of the actor's cosine learning-rate schedule
  float log_std_min = -20.0f;        ///< the Gaussian actor's log σ is clamped to [min, max]
  float log_std_max = 2.0f;
};

/// \brief What one update measured.
struct IqlLosses {
  float value_loss = 0.0f;
  float q_loss = 0.0f;
  float actor_loss = 0.0f;
  float actor_lr = 0.0f;  ///< the learning rate this update's actor step used
};

/// \brief The IQL learner: twin Q with a target copy, V, the actor and their optimisers.
///
/// Every buffer is sized at construction for `batchSize` rows, so an update of that size allocates
/// nothing. Batches hold normalised states (`normalizer`, empty = none, applied by policy() to env
/// observations) and rewards already scaled (offline_dataset.h). The actor outputs tanh(MLP(s)) in
/// [-1, 1] (max_action = 1); evaluation uses that mean.
class Iql : public Agent {
 public:
  Iql(int stateDim, int actionDim, int batchSize, IqlConfig config, std::uint64_t seed,
      StateNormalizer normalizer = {});
  Iql(const Iql&) = delete;  // policy_ refers to actor_
  Iql& operator=(const Iql&) = delete;

  /// One training iteration on `batch`: V, then Q (and its target), then the actor.
  void update(const TransitionBatch& batch) override;
  /// the losses of the last update
  const IqlLosses& lastLosses() const { return last_; }

  std::string algorithm() const override { return "iql"; }
  /// the deterministic action (the Gaussian's mean) on raw env observations
  Policy& policy() override { return policy_; }
  StateNormalizer stateNormalizer() const override { return policy_.normalizer(); }
  /// value_loss, q_loss, actor_loss, actor_lr
  std::vector<std::pair<std::string, double>> lastMetrics() const override;
  std::int64_t updates() const override { return iterations_; }

  /// Networks in state-file naming: "actor/", "actor/log_std" (Gaussian), "q1/", "q2/",
  /// "q1_target/", "q2_target/", "value/".
  void saveNetworks(ModelState& state) const;
  void loadNetworks(const ModelState& state);
  /// Networks plus optimiser moments and the iteration count: everything a resume needs.
  void saveCheckpoint(ModelState& state) const override;
  void loadCheckpoint(const ModelState& state) override;

  /// the deterministic action (the Gaussian's mean) on normalised states
  DeterministicActor& actor() { return actor_; }
  /// The networks the last update stepped; each parameter's `grad` holds that update's gradient (for
  /// cross-checks).
  const nn::Mlp& q1() const { return q1_; }
  const nn::Mlp& q2() const { return q2_; }
  const nn::Mlp& value() const { return value_; }
  /// what the actor's optimiser steps: the network's parameters, then log σ (Gaussian actor only)
  std::vector<nn::Parameter*> actorParameters();
  const IqlConfig& config() const { return config_; }

 private:
  /// The networks (by state-file prefix) and the optimisers, listed once for save and load.
  template <class Self, class Visit>
  static void forEachNetwork(Self& self, Visit&& visit);
  template <class Self, class Visit>
  static void forEachOptimizer(Self& self, Visit&& visit);
  void valueStep(const TransitionBatch& batch, IqlLosses& losses);
  void qStep(const TransitionBatch& batch, IqlLosses& losses);
  void actorStep(const TransitionBatch& batch, IqlLosses& losses);
  void scaleRows(Eigen::Map<MatrixF>& gradient, float factor) const;

  IqlConfig config_;
  int stateDim_;
  int actionDim_;
  DeterministicActor actor_;  ///< the deterministic policy, or the Gaussian's mean tanh(MLP(s))
  NormalizingPolicy policy_;  ///< actor_ behind the dataset's state normalisation
  nn::Parameter logStd_;      ///< state-independent log σ of the Gaussian actor (1 x A, starts at 0)
  nn::Mlp q1_, q2_, q1Target_, q2Target_;
  nn::Mlp value_;
  nn::Adam actorOptimizer_;
  nn::Adam qOptimizer_;
  nn::Adam valueOptimizer_;
  std::int64_t iterations_ = 0;
  IqlLosses last_;

  // Preallocated per-update buffers (batch rows).
  MatrixF stateAction_;      ///< [s, a]
  MatrixF nextValue_;        ///< V(s') before this update's V step
  MatrixF advantage_;        ///< min(Q1', Q2')(s, a) - V(s), V before its step
  MatrixF target_;           ///< r + γ (1 - d) V(s')
  MatrixF weights_;          ///< min(exp(β A), exp_adv_max)
  MatrixF inverseVariance_;  ///< 1 / σ² of the Gaussian actor (1 x A)
};

}  // namespace corimp
