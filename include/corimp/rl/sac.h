#pragma once
// Soft Actor-Critic (Haarnoja et al. 2018, with automatic entropy tuning) exactly as rlkit's
// SACTrainer (rlkit/torch/sac/sac.py), the trainer of D4RL's behaviour policies:
//
//   ã, log π   ~ π(·|s) (reparameterised, tanh-squashed)
//   L_α        = -mean(log α · (log π + H̄)),                 H̄ = -|A|
//   L_π        = mean(α · log π - min(Q1, Q2)(s, ã))
//   y          = r_scale · r + (1 - d) · γ · (min(Q1', Q2')(s', ã') - α · log π'),  ã' ~ π(·|s')
//   L_Qi       = mean((Qi(s, a) - y)²)
//
// All four losses are evaluated at the same parameters (α = exp(log α) before its step), then α, π,
// Q1, Q2 take one Adam step each and the targets move by Polyak averaging with τ.

#include <cstdint>
#include <random>
#include <vector>

#include "corimp/nn/adam.h"
#include "corimp/nn/mlp.h"
#include "corimp/rl/agent.h"
#include "corimp/rl/tanh_gaussian_actor.h"

namespace corimp {

/// \brief SAC hyper-parameters; defaults are rlkit's examples/sac.py (the D4RL generator).
struct SacConfig {
  std::vector<int> hidden_sizes{256, 256};  ///< policy and both Q networks
  float discount = 0.99f;                   ///< γ
  float soft_target_tau = 5e-3f;            ///< τ
  int target_update_period = 1;
  float policy_lr = 3e-4f;  ///< also the α learning rate, as rlkit
  float qf_lr = 3e-4f;
  float reward_scale = 1.0f;
  bool use_automatic_entropy_tuning = true;
  float target_entropy = 0.0f;  ///< used only if target_entropy_set; default -|A|
  bool target_entropy_set = false;
  int batch_size = 256;  ///< read by the training loop
};

/// \brief What the last update measured.
struct SacMetrics {
  float qf1_loss = 0.0f, qf2_loss = 0.0f, policy_loss = 0.0f, alpha_loss = 0.0f;
  float alpha = 1.0f, mean_q = 0.0f, mean_log_pi = 0.0f;
};

/// \brief The SAC learner: tanh-Gaussian actor, twin Q networks and their targets, α.
///
/// An update allocates nothing once the first batch of a given size has been seen.
class Sac : public Agent {
 public:
  Sac(int observationDim, int actionDim, SacConfig config, std::uint64_t seed);
  Sac(const Sac&) = delete;  // the optimisers hold pointers into the networks and log α
  Sac& operator=(const Sac&) = delete;

  /// One update, drawing the two reparameterisation noises from N(0, 1).
  void update(const TransitionBatch& batch) override;
  /// One update with the standard-normal noise given (batch rows x action dims each) for the policy
  /// at s and at s', so a reference implementation can be fed the identical draws.
  void update(const TransitionBatch& batch, const MatrixF& noise, const MatrixF& nextNoise);

  std::string algorithm() const override { return "sac"; }
  Policy& policy() override { return actor_; }
  std::vector<std::pair<std::string, double>> lastMetrics() const override;
  std::int64_t updates() const override { return updates_; }
  /// "actor/", "qf1/", "qf2/", "target_qf1/", "target_qf2/", "log_alpha", optimiser moments under
  /// "adam/<net>/", counters, and the noise generators of the updates and of the actor's exploration
  void saveCheckpoint(ModelState& state) const override;
  void loadCheckpoint(const ModelState& state) override;

  const SacMetrics& metrics() const { return metrics_; }
  const SacConfig& config() const { return config_; }
  TanhGaussianActor& actor() { return actor_; }
  nn::Mlp& qf1() { return qf1_; }
  nn::Mlp& qf2() { return qf2_; }
  nn::Mlp& targetQf1() { return targetQf1_; }
  nn::Mlp& targetQf2() { return targetQf2_; }
  float logAlpha() const { return logAlpha_.value(0, 0); }

 private:
  /// The Q networks and the optimisers by state-file prefix (the actor and log α are saved apart),
  /// listed once for save and load.
  template <class Self, class Visit>
  static void forEachPart(Self& self, Visit&& visit);
  /// Policy and α losses; leaves the actor's gradients in place. Returns α used by both losses.
  float policyAndAlphaLoss(const TransitionBatch& batch, const MatrixF& noise);
  void qLosses(const TransitionBatch& batch, const MatrixF& nextNoise, float alpha);

  SacConfig config_;
  int observationDim_, actionDim_;
  float targetEntropy_;
  TanhGaussianActor actor_;
  nn::Mlp qf1_, qf2_, targetQf1_, targetQf2_;
  nn::Parameter logAlpha_;
  nn::Adam alphaOptimizer_, policyOptimizer_, qf1Optimizer_, qf2Optimizer_;
  std::mt19937_64 rng_;
  std::normal_distribution<float> standardNormal_;
  std::int64_t updates_ = 0;
  SacMetrics metrics_;

  // per-update buffers, sized by the first batch
  MatrixF noise_, nextNoise_;
  MatrixF stateAction_;      ///< [s, a] or [s, ã]
  MatrixF nextStateAction_;  ///< [s', ã']
  MatrixF q1Gradient_, q2Gradient_, actionGradient_;
  VectorF qTarget_;
};

}  // namespace corimp
