#pragma once
// experiment_node: run_experiment as a ROS node, for labs that start everything with roslaunch. Its
// settings are private params (launch/experiment.launch documents them); it runs the same library
// (experiment/experiment_runner.h), writes the same run folder, and publishes corimp/ExperimentProgress.

#include <ros/ros.h>

#include <memory>

#include "corimp/ExperimentProgress.h"
#include "corimp/experiment/experiment_runner.h"
#include "corimp/ros/param_reader.h"

namespace corimp {

class ExperimentNode {
 public:
  ExperimentNode(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Reads the params and checks the experiment file; false after one ROS_FATAL line if either is bad.
  bool initialize();
  /// Runs every pending step; false after one ROS_FATAL line if the run failed or a cell did. A Ctrl-C or
  /// shutdown stops the steps (trainings checkpoint) and returns true: resume:=true continues.
  bool run();

  /// Reads every param (config/experiment_node.yaml) and checks them; throws Error naming the bad one.
  /// Touches no topic: initialize() starts with it, and the ros_params fuzz target runs it without a master.
  void loadParams(ParamReader& params);

 private:
  void publish(const experiment::Progress& progress, const std::string& event);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  experiment::RunnerOptions options_;
  double progressPeriod_ = 10.0;
  std::string topic_ = "experiment_progress";
  ros::Publisher publisher_;
  ExperimentProgress msg_;
  ros::WallTime lastPublish_;
  std::unique_ptr<experiment::ExperimentRunner> runner_;
};

}  // namespace corimp
