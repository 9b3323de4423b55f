#include "corimp/ros/channel_dropper.h"

#include <algorithm>
#include <limits>

namespace corimp {

ChannelDropper::ChannelDropper(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool ChannelDropper::loadParams() {
  std::string pattern;
  std::string dropAs;
  int seed = 0;
  pnh_.param("input_type", inputType_, std::string("float64"));
  pnh_.param("joints", joints_, std::vector<std::string>());
  pnh_.param("input_topics", inputTopics_, std::vector<std::string>());
  pnh_.param("output_topics", outputTopics_, std::vector<std::string>());
  pnh_.param("truth_topics", truthTopics_, std::vector<std::string>());
  pnh_.param("input_state_topic", inputStateTopic_, std::string("effort_states"));
  pnh_.param("output_state_topic", outputStateTopic_, std::string("dropped/effort_states"));
  pnh_.param("truth_state_topic", truthStateTopic_, std::string("truth/effort_states"));
  pnh_.param("drop_as", dropAs, std::string("omit"));
  pnh_.param("pattern", pattern, std::string("block"));
  pnh_.param("dims", spec_.dim_count, 0);
  pnh_.param("dim_list", spec_.dim_list, std::vector<int>());
  pnh_.param("rate", spec_.rate, 0.5);
  pnh_.param("mean_burst", spec_.mean_burst, 10.0);
  pnh_.param("seed", seed, 0);
  pnh_.param("horizon", horizon_, 1000000);
  spec_.seed = static_cast<std::uint64_t>(seed);

  const std::string ns = pnh_.getNamespace();
  if (joints_.empty()) {
    ROS_FATAL("%s: param 'joints' is empty; list the relayed joints", ns.c_str());
    return false;
  }
  const std::size_t n = joints_.size();
  if (inputType_ == "float64") {
    if (inputTopics_.size() != n) {
      ROS_FATAL("%s: param 'input_topics' has %zu topics, 'joints' has %zu names", ns.c_str(), inputTopics_.size(), n);
      return false;
    }
    if (outputTopics_.empty())
      for (const std::string& joint : joints_) outputTopics_.push_back("dropped/" + joint + "/command");
    if (truthTopics_.empty())
      for (const std::string& joint : joints_) truthTopics_.push_back("truth/" + joint + "/command");
    if (outputTopics_.size() != n || truthTopics_.size() != n) {
      ROS_FATAL("%s: params 'output_topics' (%zu) and 'truth_topics' (%zu) need one topic per joint (%zu)", ns.c_str(),
                outputTopics_.size(), truthTopics_.size(), n);
      return false;
    }
  } else if (inputType_ != "joint_state") {
    ROS_FATAL("%s: param 'input_type' is '%s', expected 'float64' or 'joint_state'", ns.c_str(), inputType_.c_str());
    return false;
  }
  if (dropAs != "omit" && dropAs != "nan") {
    ROS_FATAL("%s: param 'drop_as' is '%s', expected 'omit' or 'nan'", ns.c_str(), dropAs.c_str());
    return false;
  }
  dropAsNan_ = dropAs == "nan";
  try {
    spec_.pattern = parseMissingPattern(pattern);
    mask_ = std::make_unique<MaskStream>(spec_, static_cast<int>(n), horizon_);
  } catch (const std::exception& e) {
    ROS_FATAL("%s: bad missing spec: %s", ns.c_str(), e.what());
    return false;
  }
  return true;
}

bool ChannelDropper::initialize() {
  if (!loadParams()) return false;
  const std::size_t n = joints_.size();
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  if (inputType_ == "float64") {
    steps_.assign(n, 0);
    for (std::size_t j = 0; j < n; ++j) {
      outputPubs_.push_back(nh_.advertise<std_msgs::Float64>(outputTopics_[j], 10));
      truthPubs_.push_back(nh_.advertise<std_msgs::Float64>(truthTopics_[j], 10));
      subscribers_.push_back(nh_.subscribe<std_msgs::Float64>(
          inputTopics_[j], 10, [this, j](const std_msgs::Float64::ConstPtr& msg) { effortCallback(msg, j); },
          ros::VoidConstPtr(), hints));
    }
  } else {
    steps_.assign(1, 0);
    outputPubs_.push_back(nh_.advertise<sensor_msgs::JointState>(outputStateTopic_, 10));
    truthPubs_.push_back(nh_.advertise<sensor_msgs::JointState>(truthStateTopic_, 10));
    subscribers_.push_back(nh_.subscribe(inputStateTopic_, 10, &ChannelDropper::stateCallback, this, hints));
  }
  std::string dims;
  for (int d : spec_.chosenDims(static_cast<int>(n))) dims += (dims.empty() ? "" : ",") + joints_[d];
  ROS_INFO("%s: dropping %s of [%s] (pattern %s, rate %g, mean burst %g, seed %llu) as %s", pnh_.getNamespace().c_str(),
           inputType_ == "float64" ? "Float64 messages" : "JointState entries", dims.c_str(),
           toString(spec_.pattern).c_str(), spec_.rate, spec_.mean_burst,
           static_cast<unsigned long long>(spec_.seed), dropAsNan_ ? "NaN" : "omitted values");
  return true;
}

void ChannelDropper::effortCallback(const std_msgs::Float64::ConstPtr& msg, std::size_t channel) {
  truthPubs_[channel].publish(*msg);
  const bool kept = mask_->kept(steps_[channel]++, static_cast<int>(channel));
  if (kept) {
    outputPubs_[channel].publish(*msg);
    return;
  }
  if (dropAsNan_) {
    std_msgs::Float64 nan;
    nan.data = std::numeric_limits<double>::quiet_NaN();
    outputPubs_[channel].publish(nan);
  }
}

void ChannelDropper::stateCallback(const sensor_msgs::JointState::ConstPtr& msg) {
  truthPubs_[0].publish(*msg);
  const std::uint64_t step = steps_[0]++;
  relayed_.header = msg->header;
  relayed_.name.clear();
  relayed_.position.clear();
  relayed_.velocity.clear();
  relayed_.effort.clear();
  for (std::size_t k = 0; k < msg->name.size(); ++k) {
    const auto found = std::find(joints_.begin(), joints_.end(), msg->name[k]);
    const int channel = found == joints_.end() ? -1 : static_cast<int>(found - joints_.begin());
    const bool kept = channel < 0 || mask_->kept(step, channel);
    if (!kept && !dropAsNan_) continue;
    relayed_.name.push_back(msg->name[k]);
    if (k < msg->position.size()) relayed_.position.push_back(msg->position[k]);
    if (k < msg->velocity.size()) relayed_.velocity.push_back(msg->velocity[k]);
    if (k < msg->effort.size())
      relayed_.effort.push_back(kept ? msg->effort[k] : std::numeric_limits<double>::quiet_NaN());
  }
  outputPubs_[0].publish(relayed_);
}

}  // namespace corimp
