#include "corimp/ros/imputer_node.h"

#include <algorithm>

#include <cblas.h>
#include <diagnostic_msgs/KeyValue.h>

#include "corimp/data/error.h"
#include "corimp/data/model_file.h"
#include "corimp/data/text.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/stream/live_model_check.h"
#include "corimp/stream/repair_status.h"
#include "corimp/nn/kernel.h"

namespace corimp {
namespace {

// the stream layer's clock: ros::Time as whole nanoseconds (exact)
TimeNs nanosecondsOf(ros::Time time) { return static_cast<TimeNs>(time.toNSec()); }

}  // namespace

ImputerNode::ImputerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void ImputerNode::loadParams(ParamReader& params) {
  LiveRepairConfig& c = config_;
  params.read("model_file", c.modelFile);
  params.read("joints", c.joints);
  params.read("joints_by_index", c.jointsByIndex);
  c.input = params.choice<ActionSource>("input_type", "float64", inputTypeChoices());
  params.read("effort_topics", c.effortTopics);
  params.read("effort_array_topic", c.effortArrayTopic);
  params.read("effort_state_topic", c.effortStateTopic);
  params.read("context_topic", c.contextTopic);
  params.read("context_joints", c.contextJoints);
  params.read("context_exclude_positions", c.contextExcluded);
  params.read("context_velocities", c.contextVelocities);
  params.read("context_velocity_clip", c.contextVelocityClip);
  params.read("repaired_topic", c.repairedTopic);
  params.read("repaired_joint_state_topic", c.repairedJointStateTopic);
  params.read("output_command_topics", c.outputCommandTopics);
  params.read("output_array_topic", c.outputArrayTopic);
  params.read("rate", c.rate);
  params.read("stale_after", c.staleAfter);
  params.read("max_wait", c.maxWait);
  params.read("wait_window", c.waitWindow);
  params.read("diagnostics_period", c.diagnosticsPeriod);
  params.read("queue_size", c.queueSize);
  params.read("model_id", c.modelId);
  c.contextMode = params.choice("context_mode", "model", contextModeParamChoices());
  params.read("max_context_age", c.maxContextAge);
  c.staleContextFallback = params.choice("stale_context_fallback", "zero", staleContextFallbackChoices());
  params.read("max_std", c.stdGate.maxStd);
  c.stdGate.fallback = params.choice("high_std_fallback", "hold", highStdFallbackChoices());
  params.rejectUnknown();
  c.check();
  effortIndex_ = JointIndex(c.joints, c.jointsByIndex);
  groupCommand_ = std::make_unique<GroupCommand>(c.joints);
}

bool ImputerNode::initialize() {
  const std::string ns = pnh_.getNamespace();
  if (!loadParamsOrFatal(pnh_, [this](ParamReader& params) { loadParams(params); })) return false;
  const std::size_t n = config_.joints.size();
  // One row per tick is too small to share: OpenBLAS worker threads would only add wake-up jitter and
  // spin on the cores the rest of the robot needs.
  openblas_set_num_threads(1);
  try {
    ROS_INFO("%s: %s", ns.c_str(), nn::kernelSummary().c_str());  // throws on a bad CORIMP_KERNEL
    const ModelState model = readModelFile(config_.modelFile);    // read once: checked, then loaded
    const LiveModelFit fit = checkLiveModel(model, config_.modelInputs());
    context_ = ContextRow(fit.layout, config_.jointsByIndex);
    contextMode_ = fit.mode;
    repair_ = std::make_unique<StateContextRepair>(loadImputer(model, config_.modelFile), n, contextDim(), contextMode_,
                                                   config_.stdGate, config_.repairTiming(),
                                                   [this](TimeNs stamp) { publishRepaired(stamp); });
  } catch (const std::exception& e) {
    ROS_FATAL("%s: cannot use model file '%s' for %zu joints: %s", ns.c_str(), config_.modelFile.c_str(), n, e.what());
    return false;
  }
  const Imputer& imputer = repair_->repair().imputer();
  if (!imputer.realTimeRow()) {
    ROS_WARN("%s: method '%s' has no allocation-free row path; ticks allocate (fine for tests, not for a robot)",
             ns.c_str(), imputer.name().c_str());
  }
  const StepRules rules = config_.stepRules(contextDim());
  assembler_ = std::make_unique<StepAssembler>(rules, *repair_);
  statusNames_ = {config_.joints, config_.contextTopic, contextMode_, config_.input == ActionSource::Float64MultiArray,
                  rules.waitWindow};
  stateChanges_ = std::make_unique<ChannelStateChanges>(config_.joints);
  effortValues_.assign(n, 0.0);
  effortPresent_.assign(n, 0);
  if (!connect()) return false;
  ROS_INFO("%s: repairing %s", ns.c_str(), config_.summary(imputer, contextMode_).c_str());
  return true;
}

bool ImputerNode::connect() {
  try {
    alarm_ = std::make_unique<PollAlarm>([this] { onAlarm(); });
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", pnh_.getNamespace().c_str(), e.what());
    return false;
  }
  const LiveRepairConfig& c = config_;
  const std::size_t n = c.joints.size();
  repairedMsg_.name = c.joints;
  repairedMsg_.effort.assign(n, 0.0);
  repairedMsg_.observed.assign(n, false);
  repairedMsg_.imputed.assign(n, false);
  repairedMsg_.std.assign(n, 0.0);
  repairedMsg_.model_id = c.modelId;
  jointStateMsg_.name = c.joints;
  jointStateMsg_.effort.assign(n, 0.0);
  arrayMsg_.data.assign(n, 0.0);
  repairedPub_ = nh_.advertise<corimp::RepairedEffort>(c.repairedTopic, 10);
  jointStatePub_ = nh_.advertise<sensor_msgs::JointState>(c.repairedJointStateTopic, 10);
  for (const std::string& topic : c.outputCommandTopics)
    commandPubs_.push_back(nh_.advertise<std_msgs::Float64>(topic, 10));
  arrayPub_ = nh_.advertise<std_msgs::Float64MultiArray>(c.outputArrayTopic, 10);
  diagnosticsPub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);

  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  if (c.input == ActionSource::Float64Topics) {
    for (std::size_t j = 0; j < n; ++j) {
      subscribers_.push_back(nh_.subscribe<std_msgs::Float64>(
          c.effortTopics[j], c.queueSize, [this, j](const std_msgs::Float64::ConstPtr& msg) { effortCallback(msg, j); },
          ros::VoidConstPtr(), hints));
    }
  } else if (c.input == ActionSource::Float64MultiArray) {
    subscribers_.push_back(
        nh_.subscribe(c.effortArrayTopic, c.queueSize, &ImputerNode::groupCommandCallback, this, hints));
  } else {
    subscribers_.push_back(
        nh_.subscribe(c.effortStateTopic, c.queueSize, &ImputerNode::effortStateCallback, this, hints));
  }
  if (!c.contextTopic.empty() && !c.contextFromEffortMessage()) {
    // The stamp order check must see every message: in a queue of one, a late older state arriving right after
    // the newest one would replace it unseen. Each message only refills the context row.
    const int contextQueue = std::max(c.queueSize, 10);
    subscribers_.push_back(nh_.subscribe(c.contextTopic, contextQueue, &ImputerNode::contextCallback, this, hints));
  }
  diagnosticsTimer_ =
      nh_.createWallTimer(ros::WallDuration(c.diagnosticsPeriod), &ImputerNode::publishDiagnostics, this);
  return true;
}

StreamTime ImputerNode::streamNow() {
  return {nanosecondsOf(ros::Time::now()), static_cast<TimeNs>(ros::SteadyTime::now().toNSec())};
}

void ImputerNode::follow(StreamTime now, const StepWakeups& wakeups) {
  if (wakeups.clockWentBackBy > 0)
    ROS_WARN("%s: clock jumped back %.3f s; receipt times and deadlines start over", pnh_.getNamespace().c_str(),
             static_cast<double>(wakeups.clockWentBackBy) * 1e-9);
  if (wakeups.watchdogAt != StepWakeups::kUnchanged) {
    ros::Time at;
    alarm_->armAt(at.fromNSec(static_cast<std::uint64_t>(wakeups.watchdogAt)));
  }
  if (wakeups.windowEndsAt != StepWakeups::kUnchanged) {
    ros::WallDuration after;
    alarm_->armAfter(after.fromNSec(wakeups.windowEndsAt - now.steady));
  }
  if (wakeups.ticks > 0) logStateChanges();
}

void ImputerNode::effortCallback(const std_msgs::Float64::ConstPtr& msg, std::size_t channel) {
  const StreamTime now = streamNow();
  follow(now, assembler_->onEffort(now, channel, msg->data));
}

void ImputerNode::effortStateCallback(const sensor_msgs::JointState::ConstPtr& msg) {
  const StreamTime now = streamNow();
  // The step's own state first, from the same message: a second subscription to the topic would be called after
  // this one, and the tick would see the state of the message before (causal: s_{t-1}; delayed: (s_{t-1}, s_t)).
  if (config_.contextFromEffortMessage()) takeContext(now, *msg);
  if (msg->name.empty() && !config_.jointsByIndex)
    ROS_ERROR_ONCE("%s", namelessJointStateError(pnh_.getNamespace(), config_.effortStateTopic).c_str());
  effortIndex_.pick(msg->name, msg->effort, effortValues_, effortPresent_);
  // derived data carries the stamp of what it was derived from, so a replay can be matched to its source
  const TimeNs stamp = msg->header.stamp.isZero() ? StateContextRepair::kStampIsTick : nanosecondsOf(msg->header.stamp);
  follow(now, assembler_->onJointState(now, effortValues_, effortPresent_, stamp));
}

void ImputerNode::groupCommandCallback(const std_msgs::Float64MultiArray::ConstPtr& msg) {
  const StreamTime now = streamNow();
  try {
    groupCommand_->read(msg->layout.dim, msg->layout.data_offset, msg->data);
  } catch (const Error& e) {
    // A sender that gets it wrong gets it wrong every step: one line a diagnostics period, not one per message.
    ++badGroupCommands_;
    const ros::WallTime wall = ros::WallTime::now();
    if (wall >= nextBadGroupLog_) {
      nextBadGroupLog_ = wall + ros::WallDuration(config_.diagnosticsPeriod);
      ROS_ERROR("%s: dropped a Float64MultiArray on '%s' (%llu so far): %s", pnh_.getNamespace().c_str(),
                config_.effortArrayTopic.c_str(), static_cast<unsigned long long>(badGroupCommands_), e.what());
    }
    return;
  }
  follow(now, assembler_->onGroupCommand(now, groupCommand_->values(), groupCommand_->present()));
}

void ImputerNode::contextCallback(const sensor_msgs::JointState::ConstPtr& msg) { takeContext(streamNow(), *msg); }

void ImputerNode::takeContext(StreamTime now, const sensor_msgs::JointState& msg) {
  const auto writeRow = [this, &msg](Eigen::Ref<RowVectorF> row) {
    context_.take(msg.name, msg.position, msg.velocity);
    context_.write(row.data());
  };
  follow(now, assembler_->onState(now, nanosecondsOf(msg.header.stamp), writeRow));
}

void ImputerNode::onAlarm() {
  const StreamTime now = streamNow();
  follow(now, assembler_->onDeadline(now));
}

void ImputerNode::publishRepaired(TimeNs stamp) {
  const LiveRepair& repair = repair_->repair();
  const std::vector<double>& effort = repair.effort();
  const std::size_t n = config_.joints.size();
  repairedMsg_.header.stamp.fromNSec(static_cast<std::uint64_t>(stamp));
  jointStateMsg_.header.stamp = repairedMsg_.header.stamp;
  for (std::size_t j = 0; j < n; ++j) {
    repairedMsg_.effort[j] = effort[j];
    repairedMsg_.observed[j] = repair.imputed()[j] == 0;
    repairedMsg_.imputed[j] = repair.imputed()[j] != 0;
    repairedMsg_.std[j] = repair.stdDev()[j];
    jointStateMsg_.effort[j] = effort[j];
    arrayMsg_.data[j] = effort[j];
  }
  repairedPub_.publish(repairedMsg_);
  jointStatePub_.publish(jointStateMsg_);
  arrayPub_.publish(arrayMsg_);
  for (std::size_t j = 0; j < n; ++j) {
    commandMsg_.data = effort[j];
    commandPubs_[j].publish(commandMsg_);
  }

  const std::uint8_t causes = repair.fallbackCauses();
  assembler_->events().repaired(causes);
  totals_.published(causes, static_cast<double>(streamNow().steady - assembler_->lastArrival()) * 1e-9);
  logFallbackChange();
}

void ImputerNode::logStateChanges() {
  // At most a line per diagnostics period, saying the changes since the last one: channels that flap (a
  // loaded sender, a burst) would otherwise log a line per tick, each also published on /rosout. The
  // changes in between are counted on /diagnostics.
  const ros::WallTime now = ros::WallTime::now();
  if (now < nextStateLog_) return;
  const std::string& ns = pnh_.getNamespace();
  if (!loggedNoContext_ && !assembler_->contextSeen() && contextDim() > 0) {
    loggedNoContext_ = true;
    ROS_WARN("%s: no message on context_topic '%s' yet; until one arrives %s", ns.c_str(), config_.contextTopic.c_str(),
             contextMode_ == ContextMode::Delayed ? "the missing channels hold their last value"
                                                  : "the model repairs with a zero context");
  }
  if (!stateChanges_->changed(assembler_->buffer())) return;
  const ChannelStateChanges::Report report = stateChanges_->report(assembler_->buffer());
  if (!report.missing.empty())
    ROS_WARN("%s: missing, now repaired: %s", ns.c_str(), joined(report.missing, ", ").c_str());
  if (!report.recovered.empty()) ROS_INFO("%s: observed again: %s", ns.c_str(), joined(report.recovered, ", ").c_str());
  nextStateLog_ = now + ros::WallDuration(config_.diagnosticsPeriod);
}

void ImputerNode::logFallbackChange() {
  const std::uint8_t causes = repair_->repair().fallbackCauses();
  if (causes == loggedFallbackCauses_) return;
  loggedFallbackCauses_ = causes;
  const std::string& ns = pnh_.getNamespace();
  if (causes) {
    ROS_WARN("%s: fallback for model '%s': %s", ns.c_str(), repair_->repair().imputer().name().c_str(),
             fallbackCauseText(causes).c_str());
  } else {
    ROS_INFO("%s: the model repairs every missing channel again", ns.c_str());
  }
}

void ImputerNode::publishDiagnostics(const ros::WallTimerEvent&) {
  const RepairStatus repairStatus = corimp::repairStatus(*assembler_, totals_, statusNames_, badGroupCommands_);
  diagnostic_msgs::DiagnosticStatus status;
  status.name = pnh_.getNamespace() + ": live repair";
  status.hardware_id = config_.modelId;
  status.level = repairStatus.warn ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
  status.message = repairStatus.message;
  for (const auto& [key, value] : repairStatus.values) {
    diagnostic_msgs::KeyValue pair;
    pair.key = key;
    pair.value = value;
    status.values.push_back(pair);
  }
  totals_.startPeriod();
  assembler_->events().reset();
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  array.status.push_back(status);
  diagnosticsPub_.publish(array);
}

}  // namespace corimp
