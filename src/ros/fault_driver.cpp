#include "corimp/ros/fault_driver.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/text.h"
#include "corimp/missing/step_tag.h"

namespace corimp {

FaultPlanConfig readFaultPlan(ParamReader& params, std::size_t channels) {
  FaultPlanConfig plan;
  plan.channels = channels;
  params.read("seed", plan.seed);
  params.read("steps", plan.steps);
  std::vector<std::string> kinds;
  for (const auto& choice : schedulableFaultKinds()) kinds.push_back(choice.first);
  params.read("faults", kinds);
  for (const std::string& name : kinds) {
    const FaultKind* kind = findChoice(name, schedulableFaultKinds());
    if (!kind)
      throw Error("param 'faults' has '" + name + "', expected some of " + choiceNames(schedulableFaultKinds()));
    plan.kinds.push_back(*kind);
  }
  params.read("warmup", plan.warmup);
  params.read("min_length", plan.min_length);
  params.read("max_length", plan.max_length);
  params.read("min_gap", plan.min_gap);
  params.read("max_gap", plan.max_gap);
  params.read("restart_min_down", plan.restart_min_down);
  params.read("restart_max_down", plan.restart_max_down);
  params.read("restart_gap", plan.restart_gap);
  params.read("out_of_order_lag", plan.out_of_order_lag);
  return plan;
}

ActionSource readOutputType(ParamReader& params) {
  Choices<ActionSource> outputs = inputTypeChoices();  // the driver sends commands, not JointStates
  outputs.erase(std::remove_if(outputs.begin(), outputs.end(),
                               [](const auto& choice) { return choice.second == ActionSource::JointStateEffort; }),
                outputs.end());
  return params.choice<ActionSource>("output_type", "float64", outputs);
}

FaultDriver::FaultDriver(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void FaultDriver::loadParams(ParamReader& params) {
  params.read("dataset", datasetFile_);
  params.read("joints", joints_);
  output_ = readOutputType(params);
  params.read("effort_topics", effortTopics_);
  params.read("effort_array_topic", effortArrayTopic_);
  params.read("context_topic", contextTopic_);
  std::vector<std::string> contextJoints, contextExcluded;
  params.read("context_joints", contextJoints);
  params.read("context_exclude_positions", contextExcluded);
  // the states were clipped (or not) when the dataset was made: sent as they are
  contextLayout_ = makeStateLayout(contextJoints, contextExcluded, std::numeric_limits<double>::infinity(),
                                   "params context_joints / context_exclude_positions");
  params.read("sent_topic", sentTopic_);
  params.read("rate", rate_);
  double startTime = 0.0;  // seconds of the steady clock; an XmlRpc int cannot hold nanoseconds
  params.read("start_time", startTime);
  startNs_ = std::llround(startTime * 1e9);
  params.read("storm_factor", stormFactor_);
  const FaultPlanConfig plan = readFaultPlan(params, joints_.size());
  params.rejectUnknown();

  if (datasetFile_.empty()) throw Error("param 'dataset' is not set (a D4RL file whose actions and states to send)");
  if (joints_.empty()) throw Error("param 'joints' is empty (the dataset's action dims, in order)");
  if (output_ == ActionSource::Float64Topics && effortTopics_.size() != joints_.size())
    throw Error("params 'joints' (" + std::to_string(joints_.size()) + ") and 'effort_topics' (" +
                std::to_string(effortTopics_.size()) + ") need one topic per joint");
  if (output_ == ActionSource::Float64MultiArray && effortArrayTopic_.empty())
    throw Error("param 'effort_array_topic' is empty (output_type float64_multi_array needs the group command topic)");
  if (!(rate_ > 0.0) || stormFactor_ < 2) throw Error("param 'rate' must be positive and 'storm_factor' at least 2");
  schedule_ = std::make_unique<FaultSchedule>(plan);
  data_ = readDataset(datasetFile_);
  if (data_.actionDim() != static_cast<Eigen::Index>(joints_.size()))
    throw Error("dataset '" + datasetFile_ + "' has " + std::to_string(data_.actionDim()) + " action dims, 'joints' " +
                std::to_string(joints_.size()) + " names");
  // the context imputer_node builds (StateLayout): positions of context_joints less the excluded ones, velocities
  positionColumn_ = contextLayout_.positionColumns();
  velocityColumn_ = contextLayout_.velocityColumns();
  if (!contextTopic_.empty() && data_.stateDim() != contextLayout_.width())
    throw Error("dataset '" + datasetFile_ + "' has " + std::to_string(data_.stateDim()) + " state columns, but " +
                std::to_string(contextLayout_.joints.size()) + " context_joints less " +
                std::to_string(contextLayout_.excluded_positions.size()) + " excluded positions make " +
                std::to_string(contextLayout_.width()));
}

bool FaultDriver::initialize() {
  try {
    ParamReader params(pnh_);
    loadParams(params);
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", pnh_.getNamespace().c_str(), e.what());
    return false;
  }
  periodNs_ = static_cast<std::int64_t>(std::llround(1e9 / rate_));
  if (startNs_ == 0) startNs_ = steadyNanoseconds() + 1000000000;
  if (output_ == ActionSource::Float64MultiArray) {
    arrayPub_ = nh_.advertise<std_msgs::Float64MultiArray>(effortArrayTopic_, 100);
  } else {
    for (const std::string& topic : effortTopics_) effortPubs_.push_back(nh_.advertise<std_msgs::Float64>(topic, 100));
  }
  commands_.assign(joints_.size(), 0.0);
  dropped_.assign(joints_.size(), 0);
  efforts_.resize(joints_.size());
  groupCommand_.data.reserve(joints_.size());
  groupCommand_.layout.dim.reserve(joints_.size());
  if (!contextTopic_.empty()) statePub_ = nh_.advertise<sensor_msgs::JointState>(contextTopic_, 100);
  sentPub_ = nh_.advertise<std_msgs::UInt64MultiArray>(sentTopic_, 100);
  state_.name = contextLayout_.joints;
  state_.position.assign(contextLayout_.joints.size(), 0.0);
  state_.velocity.assign(contextLayout_.joints.size(), 0.0);
  stamps_.assign(static_cast<std::size_t>(schedule_->config().out_of_order_lag) + 1, ros::Time());
  const std::string output = output_ == ActionSource::Float64MultiArray ? "group commands on " + effortArrayTopic_
                                                                        : std::string("a Float64 per joint");
  ROS_INFO("%s: %zu joints from %s at %g Hz as %s, %lld steps, %zu faults (seed %llu)", pnh_.getNamespace().c_str(),
           joints_.size(), datasetFile_.c_str(), rate_, output.c_str(),
           static_cast<long long>(schedule_->config().steps), schedule_->events().size(),
           static_cast<unsigned long long>(schedule_->config().seed));
  return true;
}

void FaultDriver::sleepUntil(std::int64_t ns) const {
  const timespec at{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
  }
}

void FaultDriver::run() {
  const std::int64_t steps = schedule_->config().steps;
  std::int64_t step = std::max<std::int64_t>(0, (steadyNanoseconds() - startNs_) / periodNs_);
  while (ros::ok() && step < steps) {
    const std::int64_t dueNs = startNs_ + step * periodNs_;
    sleepUntil(dueNs);
    ros::spinOnce();  // /clock, under simulated time
    publishStep(step);
    if (const FaultEvent* event = schedule_->at(step); event && event->kind == FaultKind::Storm) storm(*event, dueNs);
    const std::int64_t due = (steadyNanoseconds() - startNs_) / periodNs_;
    const std::int64_t next = std::max(step + 1, due);
    skipped_ += static_cast<std::uint64_t>(next - step - 1);
    step = next;
  }
  flushSent();
  ROS_INFO("%s: done at step %lld; %llu steps skipped (woke up too late)", pnh_.getNamespace().c_str(),
           static_cast<long long>(step), static_cast<unsigned long long>(skipped_));
}

void FaultDriver::publishState(std::int64_t step, ros::Time stamp) {
  const Eigen::Index row = static_cast<Eigen::Index>(step % data_.rows());
  for (std::size_t i = 0; i < contextLayout_.joints.size(); ++i) {
    state_.position[i] = positionColumn_[i] >= 0 ? data_.observations(row, positionColumn_[i]) : 0.0;
    state_.velocity[i] = data_.observations(row, velocityColumn_[i]);
  }
  state_.header.stamp = stamp;
  statePub_.publish(state_);
}

void FaultDriver::publishStep(std::int64_t step) {
  const FaultEvent* event = schedule_->at(step);
  const FaultKind kind = event ? event->kind : FaultKind::None;
  // The state first: the commands of a step are computed from it and must not reach the node before it.
  if (statePub_ && kind != FaultKind::StatePause) {
    const std::size_t ring = stamps_.size();
    ros::Time stamp = ros::Time::now();
    // duplicate stamps: every other step keeps the last stamp, and each state goes out twice
    if (kind == FaultKind::DuplicateStamps && step % 2 == 1) stamp = stamps_[(step - 1) % ring];
    stamps_[step % ring] = stamp;
    publishState(step, stamp);
    if (kind == FaultKind::DuplicateStamps) statePub_.publish(state_);
    if (kind == FaultKind::OutOfOrderStamps) {
      // after the current state, an older one with the stamp it had: the node must not go back to it
      const std::int64_t old = std::max<std::int64_t>(0, step - schedule_->config().out_of_order_lag);
      ros::Time oldStamp = stamps_[old % ring];
      if (oldStamp.isZero() || oldStamp > stamp)
        oldStamp = stamp - ros::Duration(static_cast<double>(step - old) / rate_);
      publishState(old, oldStamp);
    }
  }
  const Eigen::Index row = static_cast<Eigen::Index>(step % data_.rows());
  for (std::size_t j = 0; j < commands_.size(); ++j) {
    commands_[j] = withStepTag(static_cast<double>(data_.actions(row, static_cast<Eigen::Index>(j))), step);
    dropped_[j] = 0;
    if (!event || !event->hits(j)) continue;
    if (kind == FaultKind::NanBurst) {
      commands_[j] = std::numeric_limits<double>::quiet_NaN();
    } else if (kind == FaultKind::InfBurst) {
      commands_[j] = event->infSign[j] * std::numeric_limits<double>::infinity();
    } else {
      dropped_[j] = 1;  // DropOne, DropMany, and the witness channel of the other faults
    }
  }
  logSent(step, output_ == ActionSource::Float64MultiArray ? publishGroupCommand(kind) : publishEfforts());
}

std::uint32_t FaultDriver::publishEfforts() {
  std::uint32_t finite = 0;
  for (std::size_t j = 0; j < effortPubs_.size(); ++j) {
    if (dropped_[j]) continue;
    efforts_[j].data = commands_[j];
    if (std::isfinite(commands_[j]) && effortPubs_[j].getNumSubscribers() > 0) ++finite;
    effortPubs_[j].publish(efforts_[j]);
  }
  return finite;
}

std::uint32_t FaultDriver::publishGroupCommand(FaultKind kind) {
  // Entries in `joints` order and no layout, as JointGroupEffortController takes them; a step that leaves entries
  // out labels every entry it keeps with its joint instead (GroupCommand's labelled layout).
  const bool omit = omitsFromGroupCommand(kind);
  groupCommand_.layout.dim.clear();
  groupCommand_.data.clear();
  std::uint32_t finite = 0;
  for (std::size_t j = 0; j < commands_.size(); ++j) {
    if (dropped_[j] && omit) continue;
    const double value = dropped_[j] ? std::numeric_limits<double>::quiet_NaN() : commands_[j];
    groupCommand_.data.push_back(value);
    finite += std::isfinite(value) ? 1 : 0;
    if (!omit) continue;
    groupCommand_.layout.dim.emplace_back();
    groupCommand_.layout.dim.back().label = joints_[j];
    groupCommand_.layout.dim.back().size = 1;
    groupCommand_.layout.dim.back().stride = 1;
  }
  arrayPub_.publish(groupCommand_);
  return arrayPub_.getNumSubscribers() > 0 ? finite : 0;
}

void FaultDriver::storm(const FaultEvent& event, std::int64_t dueNs) {
  for (int i = 1; i < stormFactor_ && ros::ok(); ++i) {
    sleepUntil(dueNs + periodNs_ * i / stormFactor_);
    if (event.stormChannel >= 0 && output_ == ActionSource::Float64MultiArray) {
      arrayPub_.publish(groupCommand_);  // copies of the step's array: a group command has no channel of its own
    } else if (event.stormChannel >= 0) {
      effortPubs_[event.stormChannel].publish(efforts_[event.stormChannel]);
    } else if (statePub_) {
      statePub_.publish(state_);
    }
  }
}

void FaultDriver::logSent(std::int64_t step, std::uint32_t finite) {
  sent_.data.push_back(static_cast<std::uint64_t>(step));
  sent_.data.push_back(static_cast<std::uint64_t>(steadyNanoseconds()));
  sent_.data.push_back(finite);
  if (sent_.data.size() >= 30) flushSent();
}

void FaultDriver::flushSent() {
  if (sent_.data.empty()) return;
  sentPub_.publish(sent_);
  sent_.data.clear();
}

}  // namespace corimp
