#pragma once
// channel_dropper_node: fault injection between a robot and the imputer, with the truth kept aside.

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>

#include <memory>
#include <string>
#include <vector>

#include "corimp/ros/param_reader.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/group_command.h"
#include "corimp/stream/mask_stream.h"

namespace corimp {

/// \brief Relays effort channels, dropping them per a MissingSpec, and republishes them untouched as truth.
///
/// Float64 input: channel j's k-th message is step k of channel j, so a sender that publishes every
/// joint once per control step gets block drops on the same step for all chosen joints. JointState
/// input: one message is one step, and so is a Float64MultiArray group command (read by GroupCommand). A dropped
/// value is either not sent (Float64) / left out of the message (JointState; a group command then goes out
/// labelled, one dimension per kept joint) — drop_as "omit" — or sent as NaN — drop_as "nan". A step without a
/// drop is relayed as it came.
class ChannelDropper {
 public:
  ChannelDropper(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Loads params and connects the topics; returns false after one ROS_FATAL line on a bad param.
  bool initialize();

  /// Reads every param (config/dropper.yaml) and checks them; throws Error naming the bad one. Touches no topic:
  /// initialize() starts with it, and the ros_params fuzz target runs it without a master.
  void loadParams(ParamReader& params);

 private:
  void effortCallback(const std_msgs::Float64::ConstPtr& msg, std::size_t channel);
  void stateCallback(const sensor_msgs::JointState::ConstPtr& msg);
  void groupCommandCallback(const std_msgs::Float64MultiArray::ConstPtr& msg);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;

  // ---- params ----
  ActionSource input_ = ActionSource::Float64Topics;  ///< input_type float64 | float64_multi_array | joint_state
  std::vector<std::string> joints_;
  std::vector<std::string> inputTopics_, outputTopics_, truthTopics_;
  std::string inputStateTopic_ = "effort_states";
  std::string outputStateTopic_ = "dropped/effort_states";
  std::string truthStateTopic_ = "truth/effort_states";
  std::string inputArrayTopic_ = "effort_controller/command";
  std::string outputArrayTopic_ = "dropped/effort_controller/command";
  std::string truthArrayTopic_ = "truth/effort_controller/command";
  bool dropAsNan_ = false;      ///< drop_as nan (else omit)
  bool jointsByIndex_ = false;  ///< joints_by_index: a JointState without names holds `joints` in order
  MissingSpec spec_;
  int horizon_ = 1000000;

  std::unique_ptr<MaskStream> mask_;
  std::vector<std::uint64_t> steps_;  ///< messages seen per channel (Float64) or in total (JointState, array: [0])
  std::unique_ptr<GroupCommand> groupCommand_;
  ros::WallTime nextBadGroupLog_;  ///< no bad-command line before then

  // ---- ROS communication ----
  std::vector<ros::Subscriber> subscribers_;
  std::vector<ros::Publisher> outputPubs_, truthPubs_;
  sensor_msgs::JointState relayed_;           ///< reused for the JointState relay
  std_msgs::Float64MultiArray relayedArray_;  ///< reused for the group command relay
};

}  // namespace corimp
