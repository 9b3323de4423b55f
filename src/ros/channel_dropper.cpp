#include "corimp/ros/channel_dropper.h"

#include <algorithm>
#include <limits>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/stream/joint_index.h"

namespace corimp {

ChannelDropper::ChannelDropper(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void ChannelDropper::loadParams(ParamReader& params) {
  input_ = params.choice<ActionSource>("input_type", "float64", inputTypeChoices());
  params.read("joints", joints_);
  params.read("joints_by_index", jointsByIndex_);
  params.read("input_topics", inputTopics_);
  params.read("output_topics", outputTopics_);
  params.read("truth_topics", truthTopics_);
  params.read("input_state_topic", inputStateTopic_);
  params.read("output_state_topic", outputStateTopic_);
  params.read("truth_state_topic", truthStateTopic_);
  params.read("input_array_topic", inputArrayTopic_);
  params.read("output_array_topic", outputArrayTopic_);
  params.read("truth_array_topic", truthArrayTopic_);
  dropAsNan_ = params.choice<bool>("drop_as", "omit", {{"omit", false}, {"nan", true}});
  std::string pattern = toString(spec_.pattern);
  params.read("pattern", pattern);
  params.read("dims", spec_.dim_count);
  params.read("dim_list", spec_.dim_list);
  params.read("rate", spec_.rate);
  params.read("mean_burst", spec_.mean_burst);
  params.read("seed", spec_.seed);
  params.read("horizon", horizon_);
  params.rejectUnknown();

  if (joints_.empty()) throw Error("param 'joints' is empty; list the relayed joints");
  const std::size_t n = joints_.size();
  if (input_ == ActionSource::Float64Topics) {
    if (inputTopics_.size() != n)
      throw Error("param 'input_topics' has " + std::to_string(inputTopics_.size()) + " topics, 'joints' has " +
                  std::to_string(n) + " names");
    if (outputTopics_.empty())
      for (const std::string& joint : joints_) outputTopics_.push_back("dropped/" + joint + "/command");
    if (truthTopics_.empty())
      for (const std::string& joint : joints_) truthTopics_.push_back("truth/" + joint + "/command");
    if (outputTopics_.size() != n || truthTopics_.size() != n)
      throw Error("params 'output_topics' (" + std::to_string(outputTopics_.size()) + ") and 'truth_topics' (" +
                  std::to_string(truthTopics_.size()) + ") need one topic per joint (" + std::to_string(n) + ")");
  }
  if (input_ == ActionSource::Float64MultiArray &&
      (inputArrayTopic_.empty() || outputArrayTopic_.empty() || truthArrayTopic_.empty()))
    throw Error("params 'input_array_topic', 'output_array_topic' and 'truth_array_topic' must name topics");
  groupCommand_ = std::make_unique<GroupCommand>(joints_);
  // The whole mask is drawn at start, horizon x joints bytes: beyond this the node would stall for
  // seconds, or fail to allocate, before it relays anything (and the pattern repeats after horizon steps).
  constexpr double kMaxMaskEntries = 1e8;
  if (static_cast<double>(horizon_) * static_cast<double>(n) > kMaxMaskEntries)
    throw Error("param 'horizon' is " + std::to_string(horizon_) + ": for " + std::to_string(n) +
                " joints that is more than 100000000 mask entries, drawn at start");
  try {
    spec_.pattern = parseMissingPattern(pattern);
    mask_ = std::make_unique<MaskStream>(spec_, static_cast<int>(n), horizon_);
  } catch (const std::exception& e) {
    throw Error(std::string("bad missing spec: ") + e.what());
  }
}

bool ChannelDropper::initialize() {
  if (!loadParamsOrFatal(pnh_, [this](ParamReader& params) { loadParams(params); })) return false;
  const std::size_t n = joints_.size();
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  if (input_ == ActionSource::Float64Topics) {
    steps_.assign(n, 0);
    for (std::size_t j = 0; j < n; ++j) {
      outputPubs_.push_back(nh_.advertise<std_msgs::Float64>(outputTopics_[j], 10));
      truthPubs_.push_back(nh_.advertise<std_msgs::Float64>(truthTopics_[j], 10));
      subscribers_.push_back(nh_.subscribe<std_msgs::Float64>(
          inputTopics_[j], 10, [this, j](const std_msgs::Float64::ConstPtr& msg) { effortCallback(msg, j); },
          ros::VoidConstPtr(), hints));
    }
  } else if (input_ == ActionSource::Float64MultiArray) {
    steps_.assign(1, 0);
    outputPubs_.push_back(nh_.advertise<std_msgs::Float64MultiArray>(outputArrayTopic_, 10));
    truthPubs_.push_back(nh_.advertise<std_msgs::Float64MultiArray>(truthArrayTopic_, 10));
    subscribers_.push_back(nh_.subscribe(inputArrayTopic_, 10, &ChannelDropper::groupCommandCallback, this, hints));
  } else {
    steps_.assign(1, 0);
    outputPubs_.push_back(nh_.advertise<sensor_msgs::JointState>(outputStateTopic_, 10));
    truthPubs_.push_back(nh_.advertise<sensor_msgs::JointState>(truthStateTopic_, 10));
    subscribers_.push_back(nh_.subscribe(inputStateTopic_, 10, &ChannelDropper::stateCallback, this, hints));
  }
  std::vector<std::string> dropped;
  for (int d : spec_.chosenDims(static_cast<int>(n))) dropped.push_back(joints_[d]);
  ROS_INFO("%s: dropping %s of [%s] (pattern %s, rate %g, mean burst %g, seed %llu) as %s", pnh_.getNamespace().c_str(),
           input_ == ActionSource::Float64Topics       ? "Float64 messages"
           : input_ == ActionSource::Float64MultiArray ? "Float64MultiArray entries"
                                                       : "JointState entries",
           joined(dropped).c_str(), toString(spec_.pattern).c_str(), spec_.rate, spec_.mean_burst,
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
  // A nameless message (joints_by_index) holds `joints` in order: the fields' positions name them, so a dropped
  // value can only go out as NaN.
  const bool byIndex = msg->name.empty() && jointsByIndex_;
  if (msg->name.empty() && !jointsByIndex_)
    ROS_ERROR_ONCE("%s", namelessJointStateError(pnh_.getNamespace(), inputStateTopic_).c_str());
  const std::size_t fields =
      byIndex ? std::max({msg->position.size(), msg->velocity.size(), msg->effort.size()}) : msg->name.size();
  for (std::size_t k = 0; k < fields; ++k) {
    int channel = byIndex && k < joints_.size() ? static_cast<int>(k) : -1;
    if (!byIndex) {
      const auto found = std::find(joints_.begin(), joints_.end(), msg->name[k]);
      if (found != joints_.end()) channel = static_cast<int>(found - joints_.begin());
    }
    const bool kept = channel < 0 || mask_->kept(step, channel);
    if (!kept && !dropAsNan_ && !byIndex) continue;
    if (!byIndex) relayed_.name.push_back(msg->name[k]);
    if (k < msg->position.size()) relayed_.position.push_back(msg->position[k]);
    if (k < msg->velocity.size()) relayed_.velocity.push_back(msg->velocity[k]);
    if (k < msg->effort.size())
      relayed_.effort.push_back(kept ? msg->effort[k] : std::numeric_limits<double>::quiet_NaN());
  }
  outputPubs_[0].publish(relayed_);
}

}  // namespace corimp

namespace corimp {

void ChannelDropper::groupCommandCallback(const std_msgs::Float64MultiArray::ConstPtr& msg) {
  truthPubs_[0].publish(*msg);
  try {
    groupCommand_->read(msg->layout.dim, msg->layout.data_offset, msg->data);
  } catch (const Error& e) {
    // the imputer would drop it too; one line a second, not one per step
    const ros::WallTime now = ros::WallTime::now();
    if (now >= nextBadGroupLog_) {
      nextBadGroupLog_ = now + ros::WallDuration(1.0);
      ROS_ERROR("%s: not relaying a Float64MultiArray on '%s': %s", pnh_.getNamespace().c_str(),
                inputArrayTopic_.c_str(), e.what());
    }
    return;
  }
  const std::uint64_t step = steps_[0]++;
  const std::vector<double>& values = groupCommand_->values();
  const std::vector<std::uint8_t>& present = groupCommand_->present();
  bool dropped = false;
  for (std::size_t j = 0; j < joints_.size() && !dropped; ++j)
    dropped = present[j] && !mask_->kept(step, static_cast<int>(j));
  if (!dropped) {
    outputPubs_[0].publish(*msg);
    return;
  }
  // nan: every joint in order, NaN where dropped or not sent; omit: one labelled entry per kept joint
  relayedArray_.layout.dim.clear();
  relayedArray_.layout.data_offset = 0;
  relayedArray_.data.clear();
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const bool kept = present[j] && mask_->kept(step, static_cast<int>(j));
    if (dropAsNan_) {
      relayedArray_.data.push_back(kept ? values[j] : std::numeric_limits<double>::quiet_NaN());
    } else if (kept) {
      std_msgs::MultiArrayDimension dim;
      dim.label = joints_[j];
      dim.size = 1;
      dim.stride = 1;
      relayedArray_.layout.dim.push_back(dim);
      relayedArray_.data.push_back(values[j]);
    }
  }
  outputPubs_[0].publish(relayedArray_);
}

}  // namespace corimp
