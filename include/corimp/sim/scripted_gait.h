#pragma once
// A built-in open-loop gait, the stand-in actor of sim_node and gait_dataset: periodic actions that are
// correlated across joints (one phase drives all), so an imputer has something to learn.

#include <cstdint>
#include <random>

#include "corimp/rl/policy.h"

namespace corimp {

/// \brief The gait's shape (config/sim.yaml gait_*).
struct GaitSettings {
  double frequency = 1.5;  ///< Hz of sim time
  double amplitude = 0.8;
  double noise = 0.05;  ///< std of the per-step action noise
};

/// \brief a_j(t) = clip(amplitude · sin(2π · frequency · t + 2π · j / A) + noise, -1, 1), noise ~ N(0, noise²).
///
/// Not a learned policy and not meant to walk well: it is a stand-in that gives every joint the same
/// frequency and a fixed phase offset (so each action dim is a linear function of two others) plus
/// seeded per-step noise (so no imputer can be exact). The noise std is the RMSE floor of a perfect model.
/// As a Policy it ignores the observation and keeps its own clock: its k-th act() (k = 0, 1, ...) is the
/// action at sim time (k + 1) · dt, across episodes.
class ScriptedGait : public Policy {
 public:
  /// For an env with these dims and step `dt` (s); the noise starts from `seed`.
  ScriptedGait(int observationDim, int actionDim, double dt, GaitSettings settings, std::uint64_t seed);

  int observationDim() const override { return observationDim_; }
  int actionDim() const override { return static_cast<int>(action_.size()); }
  /// the next step's action (the observation and mode are not read: the gait is open-loop)
  const VectorF& act(const VectorF& observation, ActionMode mode) override;
  /// restarts the noise (not the clock)
  void seedNoise(std::uint64_t seed) override;
  /// throws Error: the gait is a formula, it has no weights
  void saveActor(ModelState& state) const override;

  /// \name Real-Time Safe Functions
  ///@{
  /// the action at sim time `t` seconds (draws the next noise); valid until the next call
  const VectorF& actAt(double t);
  ///@}

 private:
  int observationDim_;
  double dt_;
  GaitSettings settings_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  std::int64_t steps_ = 0;  ///< act() calls so far
  VectorF action_;
};

}  // namespace corimp
