#pragma once
// imputer_node: per-joint effort channels in, the same channels out with every dropped value repaired.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>

#include <memory>
#include <string>
#include <vector>

#include "corimp/RepairedEffort.h"
#include "corimp/ros/param_reader.h"
#include "corimp/ros/poll_alarm.h"
#include "corimp/stream/channel_state_changes.h"
#include "corimp/stream/context_row.h"
#include "corimp/stream/group_command.h"
#include "corimp/stream/joint_index.h"
#include "corimp/stream/live_repair_config.h"
#include "corimp/stream/repair_status.h"
#include "corimp/stream/state_context_repair.h"
#include "corimp/stream/step_assembler.h"

namespace corimp {

/// \brief The live repair node: topics -> StepAssembler -> StateContextRepair -> RepairedEffort, JointState, Float64s.
///
/// Inputs (param input_type): one std_msgs/Float64 topic per joint (ros_control's
/// /<controller>/command), one std_msgs/Float64MultiArray group command per step (JointGroupEffortController's,
/// read by GroupCommand: NaN or an entry it lacks is missing), or the effort field of one sensor_msgs/JointState
/// topic. A bad group command (longer than `joints`, a label that is no joint) is dropped with an error line at
/// most once a diagnostics period and counted on /diagnostics. When a step ticks (a channel's FIFO, storms,
/// copies, late values, max_wait, the watchdog, clock jumps) is StepAssembler's to say; what is published per
/// channel is LiveRepair's, and when (param context_mode: at the tick, or once the next state has arrived)
/// StateContextRepair's. A repaired message carries the header stamp of the input JointState it repairs (ROS's
/// rule for derived data: a replay, on sim time or not, is matched to its source by stamp); a Float64 step, which
/// has none, and a watchdog tick carry the tick's time. With context_topic equal to effort_state_topic the
/// context is each message's own positions and velocities, read before its efforts.
///
/// The two deadlines are one PollAlarm, not ros::Timers: moving a one-shot ros::Timer at every step and
/// polling a watchdog timer at 2 / rate cost roscpp's timer thread and the spinner several wake-ups and
/// allocations per step (at 1 kHz over half the node's CPU). Every callback, the alarm's included, runs
/// on the global callback queue: one spinner thread, so no lock.
class ImputerNode {
 public:
  ImputerNode(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Loads params and the model and connects the topics; returns false after one ROS_FATAL line if a
  /// param or the model file is unusable.
  bool initialize();

  /// Reads every param (config/imputer.yaml) and checks them (LiveRepairConfig::check); throws Error naming the
  /// bad one. Touches no topic: initialize() starts with it, and the ros_params fuzz target runs it without a
  /// master.
  void loadParams(ParamReader& params);

 private:
  /// \name Real-Time Safe Functions (for a model whose realTimeRow() is true)
  ///@{
  /// Each message and the alarm become one StepAssembler call; follow() arms the alarm as it says and logs.
  /// Allocation-free on our side; roscpp's serialisation inside publish() allocates, and a log line does.
  void effortCallback(const std_msgs::Float64::ConstPtr& msg, std::size_t channel);
  void effortStateCallback(const sensor_msgs::JointState::ConstPtr& msg);
  void groupCommandCallback(const std_msgs::Float64MultiArray::ConstPtr& msg);
  void contextCallback(const sensor_msgs::JointState::ConstPtr& msg);
  /// a context message: its positions and velocities as the repair's state row
  void takeContext(StreamTime now, const sensor_msgs::JointState& msg);
  void onAlarm();
  /// arms the alarm at the deadlines `wakeups` names, logs a clock jump and the channels' state changes
  void follow(StreamTime now, const StepWakeups& wakeups);
  /// Publishes the row the repair has just made, stamped `stamp` (StateContextRepair's onRepaired).
  void publishRepaired(TimeNs stamp);
  ///@}
  static StreamTime streamNow();
  /// the alarm, the publishers and the subscribers; false after a ROS_FATAL line
  bool connect();
  void publishDiagnostics(const ros::WallTimerEvent& event);
  /// one log line per channel whose state changed (at most one a diagnostics period)
  void logStateChanges();
  /// one log line when the fallback starts, stops or changes cause
  void logFallbackChange();
  /// columns of the context row (0 without context_topic)
  std::size_t contextDim() const { return config_.contextTopic.empty() ? 0 : context_.width(); }

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  LiveRepairConfig config_;                        ///< the params (loadParams)
  ContextMode contextMode_ = ContextMode::Causal;  ///< context_mode's, or the model's

  // ---- repair state ----
  std::unique_ptr<StateContextRepair> repair_;
  std::unique_ptr<StepAssembler> assembler_;    ///< when to tick, and the counters of what arrived
  ContextRow context_;                          ///< the state row from context_topic, in the model's layout
  JointIndex effortIndex_;                      ///< `joints` in the effort JointState
  std::vector<double> effortValues_;            ///< joint_state input: the message's efforts per joint ...
  std::vector<std::uint8_t> effortPresent_;     ///< ... and which joints it carried
  std::unique_ptr<GroupCommand> groupCommand_;  ///< float64_multi_array: the message's entries per joint

  // ---- logging ----
  std::unique_ptr<ChannelStateChanges> stateChanges_;  ///< the channel states last logged
  ros::WallTime nextStateLog_;                         ///< no state-change line before then
  std::uint8_t loggedFallbackCauses_ = 0;              ///< FallbackCause bits last logged
  bool loggedNoContext_ = false;
  std::uint64_t badGroupCommands_ = 0;  ///< group commands dropped as malformed, since the start
  ros::WallTime nextBadGroupLog_;       ///< no bad-command line before then

  // ---- ROS communication ----
  std::vector<ros::Subscriber> subscribers_;
  ros::Publisher repairedPub_;
  ros::Publisher jointStatePub_;
  std::vector<ros::Publisher> commandPubs_;
  ros::Publisher arrayPub_;
  ros::Publisher diagnosticsPub_;
  ros::WallTimer diagnosticsTimer_;
  corimp::RepairedEffort repairedMsg_;  ///< preallocated outputs, refilled in place each tick
  sensor_msgs::JointState jointStateMsg_;
  std_msgs::Float64 commandMsg_;
  std_msgs::Float64MultiArray arrayMsg_;  ///< every joint's repaired effort, in `joints` order, no layout

  // ---- /diagnostics ----
  RepairTotals totals_;            ///< the published rows (counters only, so publishing stays allocation-free)
  RepairStatusNames statusNames_;  ///< what the status names besides the counters

  std::unique_ptr<PollAlarm> alarm_;  ///< last: destroyed first, so no ring reaches a half-destroyed node
};

}  // namespace corimp
