#pragma once
// rlkit's TanhGaussianPolicy, the actor of SAC and of D4RL's behaviour policies: an MLP trunk with
// separate mean and log-std heads, log std clamped to [-20, 2], action = tanh(mean + std * noise).

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "corimp/nn/mlp.h"
#include "corimp/rl/policy.h"

namespace corimp {

/// \brief A tanh-squashed diagonal Gaussian actor, batched for training and a Policy for acting.
///
/// Training: forward(states) then sample(noise) fill actions() and logProbs(); backward() turns
/// dLoss/dAction and dLoss/dLogProb into parameter gradients. Buffers grow to the largest batch and
/// are reused. act() has its own single-row buffers, so acting between updates disturbs nothing
/// an update needs across its own forward/backward.
class TanhGaussianActor : public Policy {
 public:
  static constexpr float kLogStdMin = -20.0f;  ///< rlkit LOG_SIG_MIN
  static constexpr float kLogStdMax = 2.0f;    ///< rlkit LOG_SIG_MAX

  /// rlkit's init: hidden weights U(±1/sqrt(fan)) with ptu.fanin_init's fan = out features, hidden
  /// biases 0, both heads U(±1e-3) (TanhGaussianPolicy init_w).
  TanhGaussianActor(int observationDim, int actionDim, const std::vector<int>& hiddenSizes, std::uint64_t seed);

  /// Rebuilds an actor saved by saveActor(); throws Error naming the missing or misshapen array.
  static std::unique_ptr<TanhGaussianActor> fromState(const ModelState& state);

  // ---- training (batched) ----
  /// mean and clamped log std of each row of `states`
  void forward(const Eigen::Ref<const MatrixF>& states);
  /// pre-tanh = mean + std * noise, action = tanh(pre-tanh), log π with rlkit's tanh correction
  /// -2 (log 2 - u - softplus(-2u)); `noise` holds standard-normal draws, rows x action dims
  void sample(const Eigen::Ref<const MatrixF>& noise);
  /// actions of the last sample(), rows x A
  const MatrixF& actions() const { return actions_; }
  /// log π(action | state) of the last sample(), one per row
  const VectorF& logProbs() const { return logProbs_; }
  /// Parameter gradients of a loss given dLoss/dAction (rows x A) and dLoss/dLogProb, the same for
  /// every row (SAC's α / batch). Total derivatives through the reparameterised sample, as autograd.
  void backward(const Eigen::Ref<const MatrixF>& actionGradient, float logProbGradient);

  /// trunk, mean head and log-std head parameters, in that order
  std::vector<nn::Parameter*> parameters() const;

  // ---- Policy ----
  int observationDim() const override { return static_cast<int>(trunk_.inputDim()); }
  int actionDim() const override { return static_cast<int>(mean_.outputDim()); }
  const VectorF& act(const VectorF& observation, ActionMode mode) override;
  void seedNoise(std::uint64_t seed) override {
    actRng_.seed(seed);
    standardNormal_.reset();
  }
  /// act()'s noise generator as text, and back: what a checkpoint keeps so a resumed run explores as the
  /// uninterrupted one would (the distribution caches every second draw). setNoiseState throws Error on bad text.
  std::string noiseState() const;
  void setNoiseState(const std::string& text);
  /// arrays "trunk/layer<k>/*", "mean/layer0/*", "log_std/layer0/*"; attributes policy_class =
  /// tanh_gaussian, hidden_sizes ("256,256"), observation_dim, action_dim
  void saveActor(ModelState& state) const override;
  /// copies the weights of a same-shaped actor (throws Error otherwise)
  void copyParametersFrom(const TanhGaussianActor& other);

  const std::vector<int>& hiddenSizes() const { return hiddenSizes_; }

 private:
  std::vector<int> hiddenSizes_;
  nn::Mlp trunk_;   ///< hidden layers with ReLU
  nn::Mlp mean_;    ///< rlkit last_fc
  nn::Mlp logStd_;  ///< rlkit last_fc_log_std

  // last batch (grown to the largest batch seen)
  MatrixF means_, rawLogStds_, logStds_, stds_, noise_, preTanh_, actions_;
  VectorF logProbs_;
  MatrixF meanGradient_, logStdGradient_;

  // act()
  std::mt19937_64 actRng_;
  std::normal_distribution<float> standardNormal_;
  VectorF action_;
};

}  // namespace corimp
