#include "corimp/ros/scripted_gait.h"

#include <algorithm>
#include <cmath>

namespace corimp {

ScriptedGait::ScriptedGait(int actionDim, double frequency, double amplitude, double noise, std::uint64_t seed)
    : frequency_(frequency), amplitude_(amplitude), rng_(seed), noise_(0.0, noise), action_(VectorF::Zero(actionDim)) {}

const VectorF& ScriptedGait::act(double t) {
  const double twoPi = 2.0 * M_PI;
  const auto dims = action_.size();
  for (Eigen::Index j = 0; j < dims; ++j) {
    const double a = amplitude_ * std::sin(twoPi * frequency_ * t + twoPi * static_cast<double>(j) / dims);
    action_[j] = static_cast<float>(std::clamp(a + (noise_.stddev() > 0.0 ? noise_(rng_) : 0.0), -1.0, 1.0));
  }
  return action_;
}

}  // namespace corimp
