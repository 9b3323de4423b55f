#pragma once
// sim_node: a MuJoCo locomotion env on ROS topics, so the live repair chain runs without a robot.

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>

#include <memory>
#include <string>
#include <vector>

#include "corimp/rl/policy.h"
#include "corimp/ros/scripted_gait.h"
#include "corimp/sim/mujoco_env.h"

namespace corimp {

/// \brief Steps a MujocoEnv at its control rate and publishes what a ros_control robot would.
///
/// The actor is a policy file (policies/<env>-{medium,expert}.h5, written by train_agent) or the built-in
/// ScriptedGait. Per control step k (sim time (k + 1) · dt since start): /clock (if publish_clock), then
/// sensor_msgs/JointState on joint_state_topic with the state the action is chosen in — position and
/// velocity of every hinge and slide joint, the root's included, and the applied torque (gear · action;
/// 0 for unactuated joints) — then the policy's action for joint j on command_topics[j] as
/// std_msgs/Float64 (the normalised action in [-1, 1], as a D4RL dataset holds it). Episodes restart on termination or after
/// max_episode_steps. Runs at real_time_factor × real time (0: as fast as possible, with /clock).
class SimBridge {
 public:
  SimBridge(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Loads params, the env and the policy; returns false after one ROS_FATAL line on a bad param.
  bool initialize();
  /// Runs until ROS shuts down or `steps` control steps (if positive) have been published.
  void run();

 private:
  bool loadParams();
  void publishStep(const VectorF& action, double simTime);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;

  // ---- params ----
  std::string envName_;
  std::string policy_;
  std::string actionMode_;
  int seed_ = 0;
  double realTimeFactor_ = 1.0;
  bool publishClock_ = false;
  int steps_ = 0;
  std::string jointStateTopic_;
  std::vector<std::string> commandTopics_;
  double gaitFrequency_ = 1.5;
  double gaitAmplitude_ = 0.8;
  double gaitNoise_ = 0.05;

  std::unique_ptr<MujocoEnv> env_;
  std::unique_ptr<Policy> policyFile_;  ///< the loaded policy, or null for the scripted gait
  ActionMode mode_ = ActionMode::Stochastic;
  std::unique_ptr<ScriptedGait> gait_;
  std::vector<std::string> joints_;        ///< the actuated joints, in action order
  std::vector<int> qposIndex_, dofIndex_;  ///< per JointState entry
  std::vector<int> actuatorIndex_;         ///< per JointState entry: its action dim, or -1
  std::vector<double> gear_;               ///< per JointState entry (0 if unactuated)

  // ---- ROS communication ----
  ros::Publisher clockPub_;
  ros::Publisher jointStatePub_;
  std::vector<ros::Publisher> commandPubs_;
  sensor_msgs::JointState jointStateMsg_;
};

}  // namespace corimp
