#pragma once
// What makes HalfCheetah, Hopper and Walker2d different tasks on the same planar-robot env: the
// parameters of Gym's v3 locomotion classes, with the defaults of their v2 versions (what D4RL used).

#include <cstdint>
#include <string>
#include <vector>

namespace corimp {

/// \brief Model, observation, reward, termination and reset rules of one Gym locomotion task.
struct LocomotionTask {
  std::string name;              ///< "halfcheetah", "hopper" or "walker2d"
  std::string model_path;        ///< MJCF file
  int nq = 0;                    ///< generalised positions the model must have (checked at load)
  int nv = 0;                    ///< generalised velocities the model must have
  int nu = 0;                    ///< actuators the model must have
  int frame_skip = 1;            ///< physics steps per action; dt = timestep · frame_skip
  int max_episode_steps = 1000;  ///< Gym's TimeLimit: the step that reaches it is truncated
  double action_limit = 1.0;     ///< every actuator's ctrlrange is ±this (checked at load): actions are clipped to it

  double forward_reward_weight = 1.0;  ///< reward per m/s of root x velocity
  double ctrl_cost_weight = 0.0;       ///< cost per unit of |a|² (a clipped to the action bounds)
  double healthy_reward = 0.0;         ///< alive bonus per step

  /// Episodes end when the robot is unhealthy. Healthy (all inequalities strict) means:
  /// |s| < healthy_state_bound for s in state_vector()[2:] = (qpos[2:], qvel), and
  /// min_z < qpos[1] < max_z, and min_angle < qpos[2] < max_angle.
  bool terminate_when_unhealthy = false;
  double healthy_state_bound = 0.0;
  double min_z = 0.0;
  double max_z = 0.0;
  double min_angle = 0.0;
  double max_angle = 0.0;

  double qvel_clip = 0.0;  ///< the observation clips qvel to ±qvel_clip (infinity: no clipping)

  /// reset: qpos = qpos0 + U(±scale); qvel = U(±scale), or scale·N(0,1) if gaussian_qvel_noise
  double reset_noise_scale = 0.0;
  bool gaussian_qvel_noise = false;
};

/// Gym HalfCheetah: obs qpos[1:] + qvel (17), reward dx/dt − 0.1|a|², never terminates.
LocomotionTask halfCheetahTask();
/// Gym Hopper: obs qpos[1:] + clip(qvel, ±10) (11), reward dx/dt + 1 − 1e-3|a|², falls below 0.7 m.
LocomotionTask hopperTask();
/// Gym Walker2d: obs qpos[1:] + clip(qvel, ±10) (17), reward dx/dt + 1 − 1e-3|a|², height in (0.8, 2).
LocomotionTask walker2dTask();

/// Gym v3's reward of one step of `task`: forward_reward_weight · x_velocity (m/s of the root x joint) + the
/// alive bonus (paid on every step of a task that ends when unhealthy, else only while `healthy`) −
/// ctrl_cost_weight · |clip(action, ±action_limit)|². `observed`, if given, leaves out the entries it marks 0
/// (a dropped channel's value is unknown, so it costs nothing). MujocoEnv::step and the rosbag converter's
/// reward function both compute it here.
double stepReward(const LocomotionTask& task, double x_velocity, bool healthy, const float* action,
                  const std::uint8_t* observed = nullptr);

/// The names locomotionTask accepts, in D4RL's order.
std::vector<std::string> locomotionTaskNames();

/// The task called `name`; throws Error listing the valid names if it is unknown.
LocomotionTask locomotionTask(const std::string& name);

}  // namespace corimp
