#pragma once
// The scorer of the live fault campaign: records what imputer_node publishes while fault_driver_node
// injects the faults, for reportFaultCampaign().

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/UInt64MultiArray.h>

#include <mutex>
#include <string>
#include <vector>

#include "corimp/RepairedEffort.h"
#include "corimp/metrics/fault_campaign_report.h"

namespace corimp {

/// \brief Subscribes to the node's RepairedEffort, its /diagnostics status, the driver's sent log and
/// (under simulated time) /clock, and keeps every message with its steady receipt time.
///
/// Callbacks may run on any spinner thread; finish() may be called from another.
class FaultCampaignScorer {
 public:
  /// `statusName`: the DiagnosticStatus.name of the node under test ("<node ns>: live repair").
  FaultCampaignScorer(ros::NodeHandle nh, std::vector<std::string> joints, const std::string& repairedTopic,
                      const std::string& sentTopic, std::string statusName);

  /// room for a campaign of `steps` steps, so that no callback stalls growing the record
  void reserve(std::size_t steps);
  /// whether the node's output and the driver's log are connected
  bool connected() const;
  /// outputs received so far
  std::size_t outputs() const;
  /// stops recording; the record's outputs, sent steps, statuses and clock jumps (the caller adds the rest)
  CampaignRecord finish();
  /// the first problem with a message (a RepairedEffort for other joints), or ""
  std::string error() const;

 private:
  void repairedCallback(const corimp::RepairedEffort::ConstPtr& msg);
  void sentCallback(const std_msgs::UInt64MultiArray::ConstPtr& msg);
  void diagnosticsCallback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg);
  void clockCallback(const rosgraph_msgs::Clock::ConstPtr& msg);

  std::vector<std::string> joints_;
  std::string statusName_;
  mutable std::mutex mutex_;
  bool recording_ = true;
  CampaignRecord record_;
  ros::Time lastClock_;
  std::string error_;
  std::vector<ros::Subscriber> subscribers_;
};

}  // namespace corimp
