#pragma once
// Builds a locomotion env by name, so tools and the RL loop never name a task class.

#include <map>
#include <memory>
#include <string>

#include "corimp/sim/mujoco_env.h"

namespace corimp {

/// A new env for "halfcheetah", "hopper" or "walker2d" with our MJCF model; throws Error listing the
/// valid names if `name` is unknown.
std::unique_ptr<MujocoEnv> makeEnv(const std::string& name);

/// Every env name with its action dims (what experiment configs are checked against).
std::map<std::string, int> envActionDims();

}  // namespace corimp
