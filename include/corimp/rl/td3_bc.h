#pragma once
// TD3+BC (Fujimoto & Gu 2021, "A Minimalist Approach to Offline Reinforcement Learning"): TD3 whose
// actor loss adds a behaviour-cloning term, -λ·Q(s, π(s)) + (π(s) - a)², with λ = α / mean|Q|.
// Written as sfujim/TD3_BC's TD3_BC.py `train`, so one update here is one update there.

#include <cstdint>
#include <random>

#include "corimp/data/model_file.h"
#include "corimp/nn/adam.h"
#include "corimp/nn/mlp.h"
#include "corimp/rl/agent.h"
#include "corimp/rl/deterministic_actor.h"
#include "corimp/rl/normalizing_policy.h"
#include "corimp/rl/replay_buffer.h"

namespace corimp {

/// \brief TD3+BC hyper-parameters; the defaults are the paper's for every D4RL locomotion dataset.
struct Td3BcConfig {
  float alpha = 2.5f;  ///< weight of the RL term against behaviour cloning
  float actor_lr = 3e-4f;
  float critic_lr = 3e-4f;
  float discount = 0.99f;     ///< γ
  float tau = 0.005f;         ///< Polyak rate of the target networks
  float policy_noise = 0.2f;  ///< std of the target-policy smoothing noise
  float noise_clip = 0.5f;    ///< that noise is clipped to ±noise_clip
  int policy_freq = 2;        ///< one actor (and target) update per policy_freq critic updates
  int hidden = 256;           ///< width of the two hidden layers of every network
};

/// \brief What one update measured (actor values are those of the last actor step).
struct Td3BcLosses {
  float critic_loss = 0.0f;
  float actor_loss = 0.0f;
  float lambda = 0.0f;         ///< α / mean|Q| of the last actor step
  bool actor_updated = false;  ///< this update included an actor step
};

/// \brief The TD3+BC learner: actor, twin critics, their targets and optimisers.
///
/// Every buffer is sized at construction for `batchSize` rows, so an update of that size allocates
/// nothing. Batches hold normalised states (`normalizer`, the dataset's mean/std as in the paper;
/// empty = none), which policy() applies to env observations; actions lie in [-1, 1] (max_action 1).
class Td3Bc : public Agent {
 public:
  Td3Bc(int stateDim, int actionDim, int batchSize, Td3BcConfig config, std::uint64_t seed,
        StateNormalizer normalizer = {});
  Td3Bc(const Td3Bc&) = delete;  // policy_ refers to actor_
  Td3Bc& operator=(const Td3Bc&) = delete;

  /// One training iteration on `batch`, drawing the target-policy noise from N(0, 1).
  void update(const TransitionBatch& batch) override;
  /// The same with the standard-normal noise given (batch rows x action dims), so that a
  /// reference implementation can be fed the identical noise.
  Td3BcLosses update(const TransitionBatch& batch, const MatrixF& standardNormalNoise);

  std::string algorithm() const override { return "td3bc"; }
  /// π on raw env observations
  Policy& policy() override { return policy_; }
  StateNormalizer stateNormalizer() const override { return policy_.normalizer(); }
  /// critic_loss, actor_loss, lambda (the actor values of the last actor step)
  std::vector<std::pair<std::string, double>> lastMetrics() const override;
  std::int64_t updates() const override { return iterations_; }

  /// Networks in state-file naming: "actor/", "actor_target/", "critic1/", "critic2/",
  /// "critic1_target/", "critic2_target/" (see Mlp::saveParameters).
  void saveNetworks(ModelState& state) const;
  void loadNetworks(const ModelState& state);
  /// Networks, optimiser moments, the iteration count and the noise generator: everything a resume needs.
  void saveCheckpoint(ModelState& state) const override;
  void loadCheckpoint(const ModelState& state) override;

  /// π on normalised states; its parameters' `grad` hold the last actor step's gradients
  DeterministicActor& actor() { return actor_; }
  /// the critics; their parameters' `grad` hold the last critic step's gradients (for cross-checks)
  const nn::Mlp& critic1() const { return critic1_; }
  const nn::Mlp& critic2() const { return critic2_; }
  const Td3BcConfig& config() const { return config_; }

 private:
  /// The networks (by state-file prefix) and the optimisers, listed once for save and load.
  template <class Self, class Visit>
  static void forEachNetwork(Self& self, Visit&& visit);
  template <class Self, class Visit>
  static void forEachOptimizer(Self& self, Visit&& visit);
  void criticStep(const TransitionBatch& batch, const MatrixF& noise, Td3BcLosses& losses);
  void actorStep(const TransitionBatch& batch, Td3BcLosses& losses);

  Td3BcConfig config_;
  int stateDim_;
  int actionDim_;
  DeterministicActor actor_;
  NormalizingPolicy policy_;  ///< actor_ behind the dataset's state normalisation
  nn::Mlp actorTarget_;
  nn::Mlp critic1_, critic2_, critic1Target_, critic2Target_;
  nn::Adam actorOptimizer_;
  nn::Adam criticOptimizer_;  ///< one optimiser over both critics, as the paper's code
  std::mt19937_64 rng_;
  std::normal_distribution<float> normal_;
  std::int64_t iterations_ = 0;
  Td3BcLosses last_;

  // Preallocated per-update buffers (batch rows).
  MatrixF noise_;             ///< N(0, 1) target-policy noise
  MatrixF stateAction_;       ///< [s, a]
  MatrixF nextStateAction_;   ///< [s', ã'] with the smoothed target action
  MatrixF stateActorAction_;  ///< [s, π(s)]
  MatrixF target_;            ///< y = r + γ (1 - d) min(Q1', Q2')
};

}  // namespace corimp
