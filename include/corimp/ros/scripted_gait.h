#pragma once
// A built-in open-loop gait for sim_node until trained SAC policies are committed: periodic actions
// that are correlated across joints (one phase drives all), so an imputer has something to learn.

#include <cstdint>
#include <random>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief a_j(t) = clip(amplitude · sin(2π · frequency · t + 2π · j / A) + noise, -1, 1), noise ~ N(0, noise²).
///
/// Not a learned policy and not meant to walk well: it is a stand-in that gives every joint the same
/// frequency and a fixed phase offset (so each action dim is a linear function of two others) plus
/// seeded per-step noise (so no imputer can be exact). The noise std is the RMSE floor of a perfect model.
class ScriptedGait {
 public:
  ScriptedGait(int actionDim, double frequency, double amplitude, double noise, std::uint64_t seed);

  /// \name Real-Time Safe Functions
  ///@{
  /// the action at sim time `t` seconds; valid until the next call
  const VectorF& act(double t);
  ///@}

 private:
  double frequency_;
  double amplitude_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  VectorF action_;
};

}  // namespace corimp
