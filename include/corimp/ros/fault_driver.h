#pragma once
// fault_driver_node: a robot for the live fault campaign. Publishes a rollout's effort commands (one Float64
// per joint, or one Float64MultiArray group command per step) and joint states at the control rate, and injects
// the faults of a FaultSchedule into them.

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/UInt64MultiArray.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "corimp/data/state_layout.h"
#include "corimp/data/transitions.h"
#include "corimp/metrics/fault_campaign_report.h"
#include "corimp/missing/fault_schedule.h"
#include "corimp/ros/param_reader.h"
#include "corimp/stream/converter_config.h"

namespace corimp {

/// The plan params (config/fault_driver.yaml: seed, steps, faults, the lengths), as FaultPlanConfig for
/// `channels` command channels. The scorer reads the driver's namespace with it to draw the same plan.
FaultPlanConfig readFaultPlan(ParamReader& params, std::size_t channels);
/// The param output_type: float64 (Float64Topics, the default) or float64_multi_array (Float64MultiArray). The
/// scorer reads it too: how a fault shows on /diagnostics depends on it.
ActionSource readOutputType(ParamReader& params);

/// \brief Publishes step s of the campaign at start_time + s / rate (steady clock): row s mod rows of the
/// dataset's actions on the effort topics (or as one group command on effort_array_topic), each value carrying s
/// in its low mantissa bits (step_tag.h), and the state of that row on the context topic first, then the faults
/// of step s.
///
/// On a group command a fault means what it means on the per-joint topics: a dropped channel is a NaN entry, or
/// an entry left out (omitsFromGroupCommand), a burst those entries' NaN/inf, a storm copies of the step's array,
/// a restart the array's publisher gone and back; the faults of joint_states are the same for both.
///
/// A restarted driver (the campaign kills it for PublisherRestart) resumes at the step due, so the steps
/// of its downtime are simply never sent. Each step sent is logged on `sent_topic` (step, steady ns after
/// its last command, finite values sent to a connected subscriber), ten steps to a message, for the scorer.
/// Late wake-ups skip the steps already past rather than burst them out.
class FaultDriver {
 public:
  FaultDriver(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Loads params, the dataset and the plan and advertises the topics; false after one ROS_FATAL line.
  bool initialize();
  /// Publishes every step from the one due now to the plan's last; returns when done or on shutdown.
  void run();

 private:
  /// every param (config/fault_driver.yaml), checked; throws Error naming the bad one
  void loadParams(ParamReader& params);
  void publishStep(std::int64_t step);
  void publishState(std::int64_t step, ros::Time stamp);
  /// commands_ on the per-joint topics (a dropped channel not sent); the finite values sent to a subscriber
  std::uint32_t publishEfforts();
  /// commands_ as one group command, the dropped channels as `kind` leaves them; the same count
  std::uint32_t publishGroupCommand(FaultKind kind);
  /// the storm's extra messages, spread over the rest of the period of the step due at `dueNs`
  void storm(const FaultEvent& event, std::int64_t dueNs);
  void logSent(std::int64_t step, std::uint32_t finite);
  void flushSent();
  void sleepUntil(std::int64_t ns) const;

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;

  // ---- params ----
  std::string datasetFile_;
  std::vector<std::string> joints_;
  ActionSource output_ = ActionSource::Float64Topics;  ///< output_type
  std::vector<std::string> effortTopics_;
  std::string effortArrayTopic_ = "effort_controller/command";
  std::string contextTopic_ = "joint_states";
  StateLayout contextLayout_;  ///< context_joints, context_exclude_positions: the dataset's state columns
  std::string sentTopic_ = "fault_campaign/sent";
  double rate_ = 1000.0;
  std::int64_t startNs_ = 0;  ///< steady ns of step 0 (param start_time, seconds)
  int stormFactor_ = 10;

  // ---- plan and data ----
  std::unique_ptr<FaultSchedule> schedule_;
  Transitions data_;
  std::vector<int> positionColumn_, velocityColumn_;  ///< per context joint: its observation column, or -1
  std::int64_t periodNs_ = 0;

  // ---- ROS communication ----
  std::vector<ros::Publisher> effortPubs_;
  ros::Publisher arrayPub_;
  ros::Publisher statePub_;
  ros::Publisher sentPub_;
  std::vector<double> commands_;              ///< this step's command per channel, the faults' NaN/inf in
  std::vector<std::uint8_t> dropped_;         ///< per channel: 1 where this step does not send it
  std::vector<std_msgs::Float64> efforts_;    ///< this step's command per channel (kept for a storm)
  std_msgs::Float64MultiArray groupCommand_;  ///< this step's group command (kept for a storm)
  sensor_msgs::JointState state_;
  std_msgs::UInt64MultiArray sent_;
  std::vector<ros::Time> stamps_;  ///< the stamp each recent step's state went out with (a ring)
  std::uint64_t skipped_ = 0;
};

}  // namespace corimp
