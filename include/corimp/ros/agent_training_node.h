#pragma once
// train_agent_node: train_agent as a ROS node. Its settings are private params (config/train.yaml)
// whose defaults are train_agent's; it trains through the same library path (rl/agent_training.h),
// writes the same run directory and publishes corimp/TrainingProgress as it goes.

#include <ros/ros.h>

#include <memory>

#include "corimp/rl/agent_training.h"
#include "corimp/ros/training_job.h"
#include "corimp/sim/mujoco_env.h"

namespace corimp {

/// \brief An agent training run driven by ROS params, reporting on a topic.
///
/// Progress goes out when the run starts, at every progress_period, after every evaluation, and once
/// at the end (done): finished (actor_final.h5 and, offline, summary.json written), interrupted (a
/// Ctrl-C or shutdown stopped it between two steps; checkpoint.h5 written, resume: true continues) or
/// failed.
class AgentTrainingNode {
 public:
  AgentTrainingNode(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Reads the params, waits for the dataset if asked to, reads it and builds the agent; returns
  /// false after one ROS_FATAL line if anything is unusable.
  bool initialize();
  /// Trains to the end or to a stop request; returns false after one ROS_FATAL line if training fails.
  bool run();

  /// Reads every param (config/train.yaml) and checks them; false after one ROS_FATAL line (and a "failed"
  /// TrainingProgress) on a bad one. Reads no file: initialize() starts with it, and the ros_params fuzz
  /// target runs it without a master.
  bool loadParams(ParamReader& params);

 private:
  void onProgress(const TrainingLoopProgress& progress);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  AgentTrainingSettings settings_;
  TrainingJob job_;
  std::unique_ptr<MujocoEnv> evalEnv_, trainEnv_;
  std::unique_ptr<AgentTraining> training_;
};

}  // namespace corimp
