#pragma once
// repair_monitor: how good the live repair is, against the dropper's ground truth, while it runs.

#include <ros/ros.h>
#include <std_msgs/Float64.h>

#include <array>
#include <deque>
#include <string>
#include <vector>

#include "corimp/RepairedEffort.h"
#include "corimp/ros/param_reader.h"

namespace corimp {

/// \brief Running error sums of one joint (or of all joints) over the entries the imputer filled.
struct RepairErrors {
  std::uint64_t imputed = 0;  ///< entries the imputer filled (channel missing at that tick)
  double sse_model = 0.0;     ///< Σ (repaired − truth)² over them
  double sse_zero = 0.0;      ///< Σ truth² over them: what zero-fill (the paper's missing = 0.0) scores
  double sse_hold = 0.0;  ///< Σ (last observed value − truth)²: what a controller holding its last command scores
  std::uint64_t observed = 0;           ///< entries that arrived and were passed through
  double observed_max_abs_error = 0.0;  ///< max |repaired − truth| over them (0 = bit-exact pass-through)

  double rmseModel() const;
  double rmseZero() const;
  double rmseHold() const;
};

/// \brief Pairs each RepairedEffort with the truth of the same control step and accumulates RepairErrors.
///
/// Truth comes from the dropper's per-joint truth topics (one Float64 per channel per step, no stamp), so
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
  /// the table printed every print_period
  std::string table() const;
  /// prints the tick count and table() to stdout
  void print() const;

  /// Reads every param (config/monitor.yaml) and checks them; throws Error naming the bad one. Touches no topic:
  /// initialize() starts with it, and the ros_params fuzz target runs it without a master.
  void loadParams(ParamReader& params);

 private:
  void truthCallback(const ros::MessageEvent<const std_msgs::Float64>& event, std::size_t channel);
  void repairedCallback(const corimp::RepairedEffort::ConstPtr& msg);
  /// scores every pending repaired message whose step is complete as of truth receipt time `now`
  void scoreComplete(ros::Time now);
  void score(const corimp::RepairedEffort& msg);
  void printTable(const ros::WallTimerEvent& event);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;

  // ---- params ----
  std::vector<std::string> joints_;
  std::vector<std::string> truthTopics_;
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
  std::vector<double> lastObserved_;  ///< per joint, for the hold-last baseline
  std::deque<corimp::RepairedEffort::ConstPtr> pending_;
  std::vector<RepairErrors> perJoint_;
  RepairErrors total_;
  std::uint64_t ticks_ = 0;
  std::uint64_t lateTicks_ = 0;
  std::uint64_t unmatched_ = 0;  ///< repaired messages with no truth in their window (start-up)

  // ---- ROS communication ----
  std::vector<ros::Subscriber> subscribers_;
  ros::WallTimer printTimer_;
};

}  // namespace corimp
