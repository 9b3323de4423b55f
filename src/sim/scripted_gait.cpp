#include "corimp/sim/scripted_gait.h"

#include <algorithm>
#include <cmath>

#include "corimp/data/error.h"

namespace corimp {

ScriptedGait::ScriptedGait(int observationDim, int actionDim, double dt, GaitSettings settings, std::uint64_t seed)
    : observationDim_(observationDim),
      dt_(dt),
      settings_(settings),
      rng_(seed),
      noise_(0.0, settings.noise),
      action_(VectorF::Zero(actionDim)) {
  if (!(settings.noise >= 0.0)) throw Error("gait noise must not be negative, got " + std::to_string(settings.noise));
}

const VectorF& ScriptedGait::act(const VectorF&, ActionMode) {
  ++steps_;
  return actAt(static_cast<double>(steps_) * dt_);
}

const VectorF& ScriptedGait::actAt(double t) {
  const double twoPi = 2.0 * M_PI;
  const auto dims = action_.size();
  for (Eigen::Index j = 0; j < dims; ++j) {
    const double a =
        settings_.amplitude * std::sin(twoPi * settings_.frequency * t + twoPi * static_cast<double>(j) / dims);
    action_[j] = static_cast<float>(std::clamp(a + (settings_.noise > 0.0 ? noise_(rng_) : 0.0), -1.0, 1.0));
  }
  return action_;
}

void ScriptedGait::seedNoise(std::uint64_t seed) {
  rng_.seed(seed);
  noise_.reset();  // drop a normal value drawn from the old seed's stream
}

void ScriptedGait::saveActor(ModelState&) const {
  throw Error("the scripted gait is a formula, not a trained actor: it has no weights to save");
}

}  // namespace corimp
