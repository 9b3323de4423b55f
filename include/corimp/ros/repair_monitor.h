#pragma once
// repair_monitor: how good the live repair is, against the dropper's ground truth, while it runs.

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>

#include <array>
#include <deque>
#include <string>
#include <vector>

#include "corimp/RepairedEffort.h"
#include "corimp/ros/param_reader.h"
#include "corimp/stream/joint_index.h"

namespace corimp {

/// \brief Running error sums of one joint (or of all joints) over the entries the imputer filled.
struct RepairErrors {
  std::uint64_t imputed = 0;                ///< entries the imputer filled (channel missing at that tick), scored
  std::uint64_t before_first_observed = 0;  ///< ... before the channel's first observed value: not scored
  double sse_model = 0.0;                   ///< Σ (repaired − truth)² over them
  double sse_zero = 0.0;                    ///< Σ truth² over them: what zero-fill (the paper's missing = 0.0) scores
  double sse_hold = 0.0;  ///< Σ (last observed value − truth)²: what a controller holding its last command scores
  std::uint64_t observed = 0;           ///< entries that arrived and were passed through
  double observed_max_abs_error = 0.0;  ///< max |repaired − truth| over them (0 = bit-exact pass-through)
  std::uint64_t nonfinite = 0;          ///< repaired values that were NaN or inf (must stay 0)
  double truth_sum = 0.0;               ///< Σ truth and Σ truth² over every scored entry, for truthStd()
  double truth_sum_squares = 0.0;

  double rmseModel() const;
  double rmseZero() const;
  double rmseHold() const;
  /// the truth's standard deviation over every scored entry (observed or not): the channel's scale, to read the
  /// RMSEs as a share of it
  double truthStd() const;
};

/// \brief Pairs each RepairedEffort with the truth of the same control step and accumulates RepairErrors.
///
/// truth_type joint_state: the truth is the dropper's truth JointState, and a repaired message is paired with
/// the one of the same header stamp (imputer_node stamps a repair with its input's stamp), whenever either
/// comes; a second repaired message for a stamp is counted as a duplicate, not scored, and a truth step that
/// gets no repaired message before kStampHistory later ones is counted as unanswered.
///
/// truth_type float64: the dropper's per-joint truth topics (one Float64 per channel per step, no stamp), so
/// steps are matched by time: a repaired message stamped s is scored against, per channel, the newest
/// truth received (transport receipt time) no later than s + match_window, once a truth message received
/// after s + match_window shows that step is complete. Two repaired messages less than match_window apart
/// are two ticks of one step (a channel came after max_wait): the later one is scored, the earlier counted
/// as a late tick. match_window must exceed the imputer's max_wait and stay below the step period. The
/// truth of the last kTruthHistory steps is kept, so a message published a few periods after its stamp
/// (imputer_node's context_mode delayed publishes one period late) is scored against its own step.
class RepairMonitor {
 public:
  RepairMonitor(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Loads params and connects the topics; returns false after one ROS_FATAL line on a bad param.
  bool initialize();
  /// Writes output_file (JSON if it ends in .json, else CSV; atomically) if the param is set; called on
  /// shutdown. A file it cannot write is one ROS_ERROR line.
  void writeOutput() const;

  /// errors per joint, in the order of `joints`
  const std::vector<RepairErrors>& perJoint() const { return perJoint_; }
  /// errors over all joints
  const RepairErrors& total() const { return total_; }
  std::uint64_t scoredTicks() const { return ticks_; }
  std::uint64_t lateTicks() const { return lateTicks_; }
  /// repaired messages paired with no truth
  std::uint64_t unmatched() const { return unmatched_; }
  /// truth_type joint_state: repaired messages whose stamp was already scored
  std::uint64_t duplicateStamps() const { return duplicateStamps_; }
  /// truth_type joint_state: truth steps without a repaired message, those still awaiting one included
  std::uint64_t unanswered() const;
  /// the table printed every print_period
  std::string table() const;
  /// prints the tick count and table() to stdout
  void print() const;

  /// Reads every param (config/monitor.yaml) and checks them; throws Error naming the bad one. Touches no topic:
  /// initialize() starts with it, and the ros_params fuzz target runs it without a master.
  void loadParams(ParamReader& params);

 private:
  void truthCallback(const ros::MessageEvent<const std_msgs::Float64>& event, std::size_t channel);
  void truthStateCallback(const sensor_msgs::JointState::ConstPtr& msg);
  void repairedCallback(const corimp::RepairedEffort::ConstPtr& msg);
  /// truth_type joint_state: scores `msg` if the truth of its stamp has come; false if it has not
  bool scoreByStamp(const corimp::RepairedEffort& msg);
  /// scores every pending repaired message whose step is complete as of truth receipt time `now`
  void scoreComplete(ros::Time now);
  void score(const corimp::RepairedEffort& msg);
  /// adds one repaired message with its step's truth to the sums
  void add(const corimp::RepairedEffort& msg, const std::vector<double>& truth);
  void printTable(const ros::WallTimerEvent& event);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;

  // ---- params ----
  std::vector<std::string> joints_;
  bool truthByStamp_ = false;   ///< truth_type joint_state
  bool jointsByIndex_ = false;  ///< joints_by_index: a truth JointState without names holds `joints` in order
  std::vector<std::string> truthTopics_;
  std::string truthStateTopic_ = "truth/effort_states";
  std::string repairedTopic_ = "repaired_effort";
  double printPeriod_ = 5.0;
  double matchWindow_ = 0.02;
  std::string outputFile_;

  /// \brief One truth value and when the transport received it.
  struct TruthSample {
    double value = 0.0;
    ros::Time received;
  };
  /// steps of truth kept per joint: the delayed mode's one period, plus slack for a loaded machine
  static constexpr std::size_t kTruthHistory = 8;
  std::vector<std::array<TruthSample, kTruthHistory>> truth_;  ///< per joint, a ring: newest at truthNewest_
  std::vector<std::size_t> truthNewest_;
  std::vector<double> lastObserved_;        ///< per joint, for the hold-last baseline
  std::vector<std::uint8_t> everObserved_;  ///< per joint: lastObserved_ holds a value
  std::deque<corimp::RepairedEffort::ConstPtr> pending_;
  std::vector<RepairErrors> perJoint_;
  RepairErrors total_;
  std::uint64_t ticks_ = 0;
  std::uint64_t lateTicks_ = 0;
  std::uint64_t unmatched_ = 0;  ///< repaired messages with no truth in their window (start-up)

  /// \brief truth_type joint_state: one truth step, by its stamp.
  struct StampedTruth {
    ros::Time stamp;
    std::vector<double> effort;  ///< per joint of `joints` (NaN if the message lacks it)
    int answered = 0;            ///< repaired messages scored against it
  };
  /// truth steps kept, and repaired messages waiting for their truth: a delayed row goes out a period late
  static constexpr std::size_t kStampHistory = 64;
  std::deque<StampedTruth> stampedTruth_;  ///< oldest first
  std::deque<corimp::RepairedEffort::ConstPtr> awaitingTruth_;
  std::uint64_t duplicateStamps_ = 0;
  std::uint64_t unansweredDropped_ = 0;  ///< truth steps that left stampedTruth_ without a repaired message
  JointIndex truthIndex_;

  // ---- ROS communication ----
  std::vector<ros::Subscriber> subscribers_;
  ros::WallTimer printTimer_;
};

}  // namespace corimp
