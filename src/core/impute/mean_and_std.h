#pragma once
// Private to impute/: the per-dim standardisation the learned imputers share (CORIMP, corimp_ctx, corimp_seq),
// so that a robot's torques in Nm train like D4RL's actions in [-1, 1].

#include <algorithm>
#include <cmath>
#include <utility>

namespace corimp {

/// Mean and standard deviation (population, two passes in double) of the values `visit(add)` hands to `add`;
/// `visit` is called twice and must hand the same values both times. A constant column (std at most 1e-8 of
/// its magnitude) gets std 1, so dividing by it is safe; no value at all gives (0, 1).
template <class Visit>
std::pair<float, float> meanAndStd(Visit&& visit) {
  double sum = 0, n = 0;
  visit([&](double v) {
    sum += v;
    ++n;
  });
  if (n == 0) return {0.0f, 1.0f};
  const double mean = sum / n;
  double squares = 0;
  visit([&](double v) { squares += (v - mean) * (v - mean); });
  const double sd = std::sqrt(squares / n);
  return {static_cast<float>(mean), sd > 1e-8 * std::max(1.0, std::abs(mean)) ? static_cast<float>(sd) : 1.0f};
}

}  // namespace corimp
