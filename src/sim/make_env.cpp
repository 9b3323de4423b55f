#include "corimp/sim/make_env.h"

namespace corimp {

std::unique_ptr<MujocoEnv> makeEnv(const std::string& name) {
  return std::make_unique<MujocoEnv>(locomotionTask(name));
}

std::map<std::string, int> envActionDims() {
  std::map<std::string, int> dims;
  for (const std::string& name : locomotionTaskNames()) dims[name] = makeEnv(name)->actionDim();
  return dims;
}

}  // namespace corimp
