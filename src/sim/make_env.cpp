#include "corimp/sim/make_env.h"

namespace corimp {

std::unique_ptr<MujocoEnv> makeEnv(const std::string& name) {
  return std::make_unique<MujocoEnv>(locomotionTask(name));
}

}  // namespace corimp
