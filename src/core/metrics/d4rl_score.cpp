#include "corimp/metrics/d4rl_score.h"

#include <array>
#include <utility>

#include "corimp/data/error.h"

namespace corimp {
namespace {

// d4rl/infos.py: the "-random-v0" references, which D4RL copies to every v1/v2 dataset of the task.
const std::array<std::pair<const char*, D4rlReference>, 3> kReferences = {{
    {"halfcheetah", {-280.178953, 12135.0}},
    {"hopper", {-20.272305, 3234.3}},
    {"walker2d", {1.629008, 4592.3}},
}};

}  // namespace

std::vector<std::string> d4rlTasks() {
  std::vector<std::string> names;
  for (const auto& entry : kReferences) names.emplace_back(entry.first);
  return names;
}

D4rlReference d4rlReference(const std::string& env) {
  for (const auto& entry : kReferences) {
    if (env == entry.first) return entry.second;
  }
  throw Error("d4rl score: unknown env '" + env + "', expected one of halfcheetah, hopper, walker2d");
}

double d4rlNormalizedScore(const std::string& env, double episode_return) {
  const D4rlReference ref = d4rlReference(env);
  return 100.0 * (episode_return - ref.random_return) / (ref.expert_return - ref.random_return);
}

}  // namespace corimp
