#pragma once
// The environment interface RL code sees; MuJoCo lives behind it in corimp_sim.

#include <cstdint>
#include <string>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief What one environment step returns.
struct StepResult {
  VectorF observation;  ///< observation after the step
  double reward = 0.0;
  bool terminated = false;  ///< the episode ended by the task's rules (not by the time limit)
  bool truncated = false;   ///< the episode hit the time limit
};

/// \brief A seeded, deterministic episodic environment with a box action space.
class Env {
 public:
  virtual ~Env() = default;
  /// short task name, e.g. "halfcheetah"
  virtual std::string name() const = 0;
  virtual int observationDim() const = 0;
  virtual int actionDim() const = 0;
  /// lower / upper bound of every action dimension
  virtual VectorF actionLow() const = 0;
  virtual VectorF actionHigh() const = 0;
  /// start a new episode; the same seed gives the same initial state
  virtual VectorF reset(std::uint64_t seed) = 0;
  /// apply `action` (clipped to the bounds) and advance one control step
  virtual StepResult step(const VectorF& action) = 0;
};

}  // namespace corimp
