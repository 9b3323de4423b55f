#pragma once
// imputer_node: per-joint effort channels in, the same channels out with every dropped value repaired.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "corimp/data/model_file.h"
#include "corimp/data/state_layout.h"
#include "corimp/RepairedEffort.h"
#include "corimp/ros/param_reader.h"
#include "corimp/ros/poll_alarm.h"
#include "corimp/stream/channel_buffer.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/group_command.h"
#include "corimp/stream/joint_index.h"
#include "corimp/stream/state_context_repair.h"
#include "corimp/stream/repair_events.h"

namespace corimp {

/// \brief The live repair node: channel buffers -> StateContextRepair -> RepairedEffort, JointState, Float64s.
///
/// Inputs (param input_type): one std_msgs/Float64 topic per joint (ros_control's
/// /<controller>/command), one std_msgs/Float64MultiArray group command per step (JointGroupEffortController's,
/// read by GroupCommand: NaN or an entry it lacks is missing), or the effort field of one sensor_msgs/JointState
/// topic. A group command is a whole step: it waits only for a live context's state (as Float64 steps do, up to
/// max_wait); a bad one (longer than `joints`, a label that is no joint) is dropped with an error line
/// at most once a diagnostics period and counted on /diagnostics. A tick happens as
/// soon as every live channel (one heard from within `wait_window`) has sent a new message (Float64),
/// and so has the context topic if it is live (its state explains the step's commands),
/// or on every JointState; if a channel is late, `max_wait` (of wall time, also under use_sim_time) after the
/// first arrival; and,
/// when nothing arrives at all, once 1.5 / rate has passed since the last tick (only after the first
/// input: before it, the node publishes nothing). See LiveRepair for what is published per channel, and
/// StateContextRepair for when (param context_mode: at the tick, or once the next state has arrived). A repaired
/// message carries the header stamp of the input JointState it repairs (ROS's rule for derived data: a replay,
/// on sim time or not, is matched to its source by stamp); a Float64 step, which has none, and a watchdog tick
/// carry the tick's time. With context_topic equal to effort_state_topic the context is each message's own
/// positions and velocities, read before its efforts.
///
/// Each channel's values wait in a FIFO of queue_size (ChannelBuffer), and a tick takes one of each: two steps
/// that arrive together (a sender catching up) are two ticks, in order. A channel sending more messages than
/// steps (a storm) keeps only its newest value, and its messages neither begin nor complete a step. A channel's
/// value that comes after the tick that went out without it is its value from then on, not the next step's. A context
/// JointState stamped before the newest one is ignored (an older state that arrived late). If ROS time goes back (a bag
/// played with --loop under use_sim_time), the node forgets every receipt time and deadline it holds and starts over
/// from the new time.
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

  /// Reads every param (config/imputer.yaml) and checks them; throws Error naming the bad one. Touches no topic:
  /// initialize() starts with it, and the ros_params fuzz target runs it without a master.
  void loadParams(ParamReader& params);

 private:
  /// \name Real-Time Safe Functions (for a model whose realTimeRow() is true)
  ///@{
  /// Hands the current channel values to the repair (which publishes them at once, or in delayed mode
  /// when the next state arrives). Allocation-free on our side; roscpp's serialisation inside publish()
  /// allocates, and a log line on a state change does. `withoutInput`: the watchdog's tick; the next one then
  /// follows a period later (1.5 periods after an input's tick). `maxWaitOver`: the step goes out without its
  /// late channels. `stamp`: the repaired messages' stamp, the input JointState's (kStampIsTick: the tick time, as
  /// for Float64 inputs, which carry none).
  void tick(ros::Time now, bool withoutInput = false, bool maxWaitOver = false,
            TimeNs stamp = StateContextRepair::kStampIsTick);
  /// Publishes the row the repair has just made, stamped `stamp` (StateContextRepair's onRepaired).
  void publishRepaired(TimeNs stamp);
  /// Whether ROS time went back since the last call; if it did, receipt times, deadlines and the context's
  /// stamp order start over from `now`, rows waiting for their next state go out held (and a warning says so).
  /// A log line is the only allocation.
  bool clockWentBack(ros::Time now);
  ///@}

  void effortCallback(const std_msgs::Float64::ConstPtr& msg, std::size_t channel);
  void effortStateCallback(const sensor_msgs::JointState::ConstPtr& msg);
  void groupCommandCallback(const std_msgs::Float64MultiArray::ConstPtr& msg);
  /// whether a step begins with a message and may wait for its context (Float64 and group command inputs)
  bool stepsWaitForContext() const { return input_ != ActionSource::JointStateEffort; }
  void contextCallback(const sensor_msgs::JointState::ConstPtr& msg);
  /// context_topic is effort_state_topic: each message's positions and velocities are its own step's context
  bool contextFromEffortMessage() const;
  /// starts the max_wait window at the first message after a tick
  void onArrival(ros::Time now);
  /// whether every live channel, and a live context, has sent this step's message (Float64 input)
  bool stepComplete(ros::Time now) const;
  /// ticks while every live channel (and a live context) has a value queued; opens the next step's max_wait
  /// window if a value is left
  void tickCompleteSteps(ros::Time now);
  /// ticks if the max_wait window or the watchdog period is over
  void onAlarm();
  void publishDiagnostics(const ros::WallTimerEvent& event);
  /// one log line per channel whose state changed (at most one a diagnostics period)
  void logStateChanges();
  /// one log line when the fallback starts, stops or changes cause
  void logFallbackChange();
  /// columns of the context row: contextLayout_'s (0 without context_topic)
  std::size_t contextDim() const;
  /// A model that records the state layout it was fitted on must have ours (context_velocity_clip, unset,
  /// takes the model's); false after a FATAL line naming the first differing column.
  bool contextLayoutMatches(const ModelState& model);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;

  // ---- params (loadParams) ----
  std::string modelFile_;
  std::vector<std::string> joints_;
  ActionSource input_ = ActionSource::Float64Topics;  ///< input_type float64 | float64_multi_array | joint_state
  std::vector<std::string> effortTopics_;
  std::string effortArrayTopic_ = "effort_controller/command";
  std::string effortStateTopic_ = "effort_states";
  std::string contextTopic_;
  /// context_joints, context_exclude_positions, context_velocity_clip: how a JointState becomes the state row
  StateLayout contextLayout_;
  double contextVelocityClip_ = std::numeric_limits<double>::quiet_NaN();  ///< NaN: the model's
  std::vector<double> contextPosition_, contextVelocity_;  ///< per context joint, the last finite value (0 before)
  std::string repairedTopic_ = "repaired_effort";
  std::string repairedJointStateTopic_ = "repaired_joint_states";
  std::vector<std::string> outputCommandTopics_;
  std::string outputArrayTopic_ = "repaired/effort_controller/command";
  std::string modelId_;
  ContextMode contextMode_ = ContextMode::Causal;  ///< context_mode causal | delayed
  StdGate stdGate_;                                ///< max_std, high_std_fallback
  double maxContextAge_ = 0.0;                     ///< causal: a state older than this (s) is not repaired from
  StaleContextFallback staleContextFallback_ = StaleContextFallback::Zero;  ///< ... what such a row gets instead
  double rate_ = 100.0;
  double staleAfter_ = 0.0;
  double maxWait_ = 0.0;
  double waitWindow_ = 0.0;
  double diagnosticsPeriod_ = 1.0;
  int queueSize_ = 4;

  // ---- repair state ----
  std::unique_ptr<ChannelBuffer> buffer_;
  std::unique_ptr<StateContextRepair> repair_;
  std::vector<double> values_;
  std::vector<std::uint8_t> observed_;
  std::vector<ChannelState> state_;        ///< this tick's state per channel
  std::vector<ChannelState> loggedState_;  ///< the state last logged per channel
  std::uint8_t loggedFallbackCauses_ = 0;  ///< FallbackCause bits last logged
  ros::WallTime nextStateLog_;             ///< no state-change line before then
  bool contextSeen_ = false;               ///< a context message has arrived (until then the context is 0)
  bool loggedNoContext_ = false;
  bool stepPending_ = false;       ///< a message arrived since the last tick
  ros::SteadyTime windowEnd_;      ///< when the pending step ticks without its late channels
  ros::Time watchdogDue_;          ///< when the watchdog ticks if nothing arrives
  ros::WallTime lastArrivalWall_;  ///< wall time the last input (delayed: state) message was received (latency start)
  ros::Time lastNow_;              ///< the latest ros::Time::now() seen: an earlier one is a clock jump
  ros::Time contextReceived_;      ///< when the last context message was taken
  TimeNs newestContextStamp_ = 0;  ///< header stamp of the newest context message taken (0 = none)
  int contextPending_ = 0;         ///< context messages no tick has taken yet (at most queue_size)
  int contextSinceTick_ = 0;       ///< context messages taken since the last tick (copies aside)
  RowVectorF lastContext_;         ///< the context row of the last message taken, to tell a copy
  bool contextStorming_ = false;   ///< more than two new states between the last two ticks
  JointIndex effortIndex_;         ///< `joints` in the effort JointState
  JointIndex contextIndex_;        ///< `context_joints` in the context JointState
  std::unique_ptr<GroupCommand> groupCommand_;  ///< float64_multi_array: the message's entries per joint
  int groupCommandsPending_ = 0;                ///< group commands no tick has taken yet (at most queue_size)
  std::uint64_t badGroupCommands_ = 0;          ///< group commands dropped as malformed, since the start
  std::uint64_t repeatedGroupCommands_ = 0;     ///< copies of the last array within half a period, since the start
  ros::Time lastGroupCommand_;                  ///< when the last well-formed group command arrived
  std::vector<double> lastGroupValues_;         ///< its values and which joints it held, to tell a copy
  std::vector<std::uint8_t> lastGroupPresent_;
  ros::WallTime nextBadGroupLog_;  ///< no bad-command line before then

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

  // ---- statistics for /diagnostics (counters only, so tick() stays allocation-free) ----
  std::uint64_t ticks_ = 0;
  std::uint64_t fallbackTicks_ = 0;      ///< published rows with a fallback, of any cause
  std::uint64_t highStdTicks_ = 0;       ///< ... for a standard deviation above max_std
  std::uint64_t noTransitionTicks_ = 0;  ///< ... for want of (s_t, s_{t+1}) in delayed mode
  std::uint64_t staleContextTicks_ = 0;  ///< ... for a state older than max_context_age in causal mode
  std::vector<std::uint64_t> missingTicks_;
  double latencySum_ = 0.0;  ///< seconds, since the last diagnostics message
  double latencyMax_ = 0.0;
  std::uint64_t latencyCount_ = 0;
  std::unique_ptr<RepairEvents> events_;  ///< what happened since the last diagnostics status

  std::unique_ptr<PollAlarm> alarm_;  ///< last: destroyed first, so no ring reaches a half-destroyed node
};

}  // namespace corimp
