#pragma once
// sim_node: a MuJoCo locomotion env on ROS topics, so the live repair chain runs without a robot.

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>

#include <cstdint>

#include <memory>
#include <string>
#include <vector>

#include "corimp/ros/param_reader.h"
#include "corimp/rl/policy.h"
#include "corimp/sim/mujoco_env.h"
#include "corimp/sim/scripted_gait.h"

namespace corimp {

/// \brief Steps a MujocoEnv at its control rate and publishes what a ros_control robot would.
///
/// The actor is a policy file (policies/<env>-{medium,expert}.h5, written by train_agent) or the built-in
/// ScriptedGait. Per tick n (sim time (n + 1) · dt since start): /clock (if publish_clock), then
/// sensor_msgs/JointState on joint_state_topic with the state the action is chosen in — position and
/// velocity of every hinge and slide joint, the root's included, and the applied torque (gear · action;
/// 0 for unactuated joints) — then the actor's action for joint j on command_topics[j] as
/// std_msgs/Float64 (the normalised action in [-1, 1], as a D4RL dataset holds it), then, once the env
/// has stepped, corimp/StepOutcome on outcome_topic (reward, terminated, truncated) stamped n + 1. When an
/// episode ends (termination or max_episode_steps), tick n + 1 publishes its final state (zero torques, no
/// commands) and the next episode starts at n + 2: a subscriber sees every transition of every episode.
/// Resets and actor noise are seeded as make_dataset's and gait_dataset's (collect_dataset.h), so the same
/// seed rolls out the same episodes. Runs at real_time_factor × real time (0: as fast as possible, with /clock).
class SimBridge {
 public:
  SimBridge(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Loads params, the env and the actor; returns false after one ROS_FATAL line on a bad param.
  bool initialize();
  /// Runs until ROS shuts down or `steps` control steps (if positive) have been published.
  void run();

  /// Reads every param (config/sim.yaml) and checks them; throws Error naming the bad one. Touches no topic:
  /// initialize() starts with it, and the ros_params fuzz target runs it without a master.
  void loadParams(ParamReader& params);

 private:
  /// the env and the actor the params name; throws Error naming the param
  void makeEnvAndActor();
  /// waits up to wait_for_subscribers seconds for a subscriber on joint states, outcomes and /clock
  bool waitForSubscribers();
  /// the header stamp (and /clock) of tick n: (n + 1) · dt, in whole nanoseconds so a grid at 1 / dt hits it
  ros::Time tickTime(std::int64_t tick) const;
  /// the state at `tick`, with the torques of `action`, and the commands; no action: the final state
  void publishTick(std::int64_t tick, const VectorF* action);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;

  // ---- params ----
  std::string envName_ = "halfcheetah";
  std::string policy_ = "scripted";  ///< a policy file, or the built-in gait
  ActionMode mode_ = ActionMode::Stochastic;
  std::uint64_t seed_ = 0;
  double realTimeFactor_ = 1.0;
  bool publishClock_ = false;
  int steps_ = 0;
  int episodes_ = 0;
  double waitForSubscribers_ = 0.0;
  double linger_ = 0.0;
  int queueSize_ = 10;
  std::string jointStateTopic_ = "joint_states";
  std::vector<std::string> commandTopics_;
  std::string outcomeTopic_ = "step_outcome";
  GaitSettings gait_;

  std::unique_ptr<MujocoEnv> env_;
  std::unique_ptr<Policy> actor_;    ///< the loaded policy file or the scripted gait
  std::vector<std::string> joints_;  ///< the actuated joints, in action order
  std::vector<JointLayout> layout_;  ///< per JointState entry: where its state is, what drives it

  // ---- ROS communication ----
  ros::Publisher clockPub_;
  ros::Publisher jointStatePub_;
  std::vector<ros::Publisher> commandPubs_;
  ros::Publisher outcomePub_;
  sensor_msgs::JointState jointStateMsg_;
  std::int64_t dtNs_ = 0;
};

}  // namespace corimp
