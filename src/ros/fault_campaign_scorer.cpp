#include "corimp/ros/fault_campaign_scorer.h"

#include <cmath>
#include <cstdlib>

#include "corimp/data/text.h"
#include "corimp/missing/step_tag.h"

namespace corimp {

FaultCampaignScorer::FaultCampaignScorer(ros::NodeHandle nh, std::vector<std::string> joints,
                                         const std::string& repairedTopic, const std::string& sentTopic,
                                         std::string statusName)
    : joints_(std::move(joints)), statusName_(std::move(statusName)) {
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  // queues long enough that the scorer never drops what it is to count
  subscribers_.push_back(nh.subscribe(repairedTopic, 100000, &FaultCampaignScorer::repairedCallback, this, hints));
  subscribers_.push_back(nh.subscribe(sentTopic, 10000, &FaultCampaignScorer::sentCallback, this, hints));
  subscribers_.push_back(nh.subscribe("/diagnostics", 1000, &FaultCampaignScorer::diagnosticsCallback, this));
  if (ros::Time::isSimTime())
    subscribers_.push_back(nh.subscribe("/clock", 10000, &FaultCampaignScorer::clockCallback, this));
}

void FaultCampaignScorer::reserve(std::size_t steps) {
  std::lock_guard<std::mutex> lock(mutex_);
  record_.outputs.reserve(steps + steps / 2);  // watchdog ticks come on top of the steps
  record_.sent.reserve(steps);
}

bool FaultCampaignScorer::connected() const {
  return subscribers_[0].getNumPublishers() > 0 && subscribers_[1].getNumPublishers() > 0;
}

std::size_t FaultCampaignScorer::outputs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return record_.outputs.size();
}

std::string FaultCampaignScorer::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

CampaignRecord FaultCampaignScorer::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  recording_ = false;
  return std::move(record_);
}

void FaultCampaignScorer::repairedCallback(const corimp::RepairedEffort::ConstPtr& msg) {
  CampaignOutput out;
  out.receivedNs = steadyNanoseconds();
  out.seq = msg->header.seq;
  out.effort = msg->effort;
  out.tags.assign(msg->effort.size(), -1);
  for (std::size_t j = 0; j < msg->effort.size() && j < msg->observed.size(); ++j)
    if (msg->observed[j]) out.tags[j] = stepTagOf(msg->effort[j]);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!recording_) return;
  if (msg->name != joints_ && error_.empty())
    error_ = "RepairedEffort names " + joined(msg->name) + ", expected " + joined(joints_);
  record_.outputs.push_back(std::move(out));
}

void FaultCampaignScorer::sentCallback(const std_msgs::UInt64MultiArray::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!recording_) return;
  for (std::size_t i = 0; i + 2 < msg->data.size(); i += 3) {
    record_.sent.push_back({static_cast<std::int64_t>(msg->data[i]), static_cast<std::int64_t>(msg->data[i + 1]),
                            static_cast<std::uint32_t>(msg->data[i + 2])});
  }
}

void FaultCampaignScorer::diagnosticsCallback(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
  const std::int64_t now = steadyNanoseconds();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!recording_) return;
  for (const auto& status : msg->status) {
    if (status.name != statusName_) continue;
    CampaignStatus kept{now, status.level, status.message};
    // the node's counters, as text (whole numbers; an older node wrote them as a double's six digits)
    const auto count = [](const std::string& text) { return std::llround(std::strtod(text.c_str(), nullptr)); };
    for (const auto& value : status.values) {
      if (value.key == kRepeatedGroupCommands) kept.repeatedGroupCommands = count(value.value);
      if (value.key == "bad group commands") kept.badGroupCommands = count(value.value);
    }
    record_.statuses.push_back(std::move(kept));
  }
}

void FaultCampaignScorer::clockCallback(const rosgraph_msgs::Clock::ConstPtr& msg) {
  const std::int64_t now = steadyNanoseconds();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!recording_) return;
  if (!lastClock_.isZero() && msg->clock < lastClock_) record_.clockJumpsNs.push_back(now);
  lastClock_ = msg->clock;
}

}  // namespace corimp
