#include "corimp/sim/locomotion_task.h"

#include <algorithm>
#include <limits>

#include "corimp/data/error.h"

namespace corimp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string modelPath(const char* file) { return std::string(CORIMP_MODELS_DIR) + "/" + file; }

}  // namespace

LocomotionTask halfCheetahTask() {
  LocomotionTask task;
  task.name = "halfcheetah";
  task.model_path = modelPath("half_cheetah.xml");
  task.nq = 9;
  task.nv = 9;
  task.nu = 6;
  task.frame_skip = 5;
  task.ctrl_cost_weight = 0.1;
  task.healthy_reward = 0.0;
  task.terminate_when_unhealthy = false;
  task.healthy_state_bound = kInf;
  task.min_z = -kInf;
  task.max_z = kInf;
  task.min_angle = -kInf;
  task.max_angle = kInf;
  task.qvel_clip = kInf;
  task.reset_noise_scale = 0.1;
  task.gaussian_qvel_noise = true;
  return task;
}

LocomotionTask hopperTask() {
  LocomotionTask task;
  task.name = "hopper";
  task.model_path = modelPath("hopper.xml");
  task.nq = 6;
  task.nv = 6;
  task.nu = 3;
  task.frame_skip = 4;
  task.ctrl_cost_weight = 1e-3;
  task.healthy_reward = 1.0;
  task.terminate_when_unhealthy = true;
  task.healthy_state_bound = 100.0;
  task.min_z = 0.7;
  task.max_z = kInf;
  task.min_angle = -0.2;
  task.max_angle = 0.2;
  task.qvel_clip = 10.0;
  task.reset_noise_scale = 5e-3;
  return task;
}

LocomotionTask walker2dTask() {
  LocomotionTask task;
  task.name = "walker2d";
  task.model_path = modelPath("walker2d.xml");
  task.nq = 9;
  task.nv = 9;
  task.nu = 6;
  task.frame_skip = 4;
  task.ctrl_cost_weight = 1e-3;
  task.healthy_reward = 1.0;
  task.terminate_when_unhealthy = true;
  task.healthy_state_bound = kInf;  // Walker2d has no state-range rule, only height and angle
  task.min_z = 0.8;
  task.max_z = 2.0;
  task.min_angle = -1.0;
  task.max_angle = 1.0;
  task.qvel_clip = 10.0;
  task.reset_noise_scale = 5e-3;
  return task;
}

double stepReward(const LocomotionTask& task, double x_velocity, bool healthy, const float* action,
                  const std::uint8_t* observed) {
  // D4RL's NormalizedBoxEnv clips the action to the bounds before Gym sees it, so the control cost
  // is paid on the clipped action.
  double action_sq = 0.0;
  for (int j = 0; j < task.nu; ++j) {
    if (observed && !observed[j]) continue;
    const double clipped = std::clamp(static_cast<double>(action[j]), -task.action_limit, task.action_limit);
    action_sq += clipped * clipped;
  }
  // Gym v3 pays the alive bonus on the terminating step too when episodes end on falling.
  const double alive = (healthy || task.terminate_when_unhealthy) ? task.healthy_reward : 0.0;
  return task.forward_reward_weight * x_velocity + alive - task.ctrl_cost_weight * action_sq;
}

std::vector<std::string> locomotionTaskNames() { return {"halfcheetah", "hopper", "walker2d"}; }

LocomotionTask locomotionTask(const std::string& name) {
  if (name == "halfcheetah") return halfCheetahTask();
  if (name == "hopper") return hopperTask();
  if (name == "walker2d") return walker2dTask();
  throw Error("env: unknown name '" + name + "', expected one of halfcheetah, hopper, walker2d");
}

}  // namespace corimp
