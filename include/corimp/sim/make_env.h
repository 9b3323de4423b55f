#pragma once
// Builds a locomotion env by name, so tools and the RL loop never name a task class.

#include <memory>
#include <string>

#include "corimp/sim/mujoco_env.h"

namespace corimp {

/// A new env for "halfcheetah", "hopper" or "walker2d" with our MJCF model; throws Error listing the
/// valid names if `name` is unknown.
std::unique_ptr<MujocoEnv> makeEnv(const std::string& name);

}  // namespace corimp
