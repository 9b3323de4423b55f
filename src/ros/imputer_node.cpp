#include "corimp/ros/imputer_node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

// the stream layer's clock: ros::Time and ros::Duration as whole nanoseconds (exact)
TimeNs nanosecondsOf(ros::Time time) { return static_cast<TimeNs>(time.toNSec()); }
TimeNs nanosecondsOf(ros::Duration duration) { return duration.toNSec(); }

const char* toString(ContextMode mode) { return mode == ContextMode::Delayed ? "delayed" : "causal"; }

}  // namespace

ImputerNode::ImputerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void ImputerNode::loadParams(ParamReader& params) {
  params.read("model_file", modelFile_);
  params.read("joints", joints_);
  input_ = params.choice<ActionSource>("input_type", "float64", inputTypeChoices());
  params.read("effort_topics", effortTopics_);
  params.read("effort_array_topic", effortArrayTopic_);
  params.read("effort_state_topic", effortStateTopic_);
  params.read("context_topic", contextTopic_);
  std::vector<std::string> contextJoints = joints_, contextExcluded;
  params.read("context_joints", contextJoints);
  params.read("context_exclude_positions", contextExcluded);
  params.read("context_velocity_clip", contextVelocityClip_);
  params.read("repaired_topic", repairedTopic_);
  params.read("repaired_joint_state_topic", repairedJointStateTopic_);
  params.read("output_command_topics", outputCommandTopics_);
  params.read("output_array_topic", outputArrayTopic_);
  params.read("rate", rate_);
  // the timing defaults scale with the rate
  staleAfter_ = 0.5 / rate_;
  maxWait_ = 0.25 / rate_;
  waitWindow_ = 3.0 / rate_;
  params.read("stale_after", staleAfter_);
  params.read("max_wait", maxWait_);
  params.read("wait_window", waitWindow_);
  params.read("diagnostics_period", diagnosticsPeriod_);
  params.read("queue_size", queueSize_);
  modelId_ = modelFile_;
  params.read("model_id", modelId_);
  // unset ('model'): the mode the model was fitted for (contextModeOf), known once it is read
  contextModeParam_ = params.choice<std::optional<ContextMode>>(
      "context_mode", "model",
      {{"model", std::nullopt}, {"causal", ContextMode::Causal}, {"delayed", ContextMode::Delayed}});
  maxContextAge_ = waitWindow_;
  params.read("max_context_age", maxContextAge_);
  staleContextFallback_ = params.choice<StaleContextFallback>("stale_context_fallback", "zero",
                                                              {{"zero", StaleContextFallback::Zero},
                                                               {"hold", StaleContextFallback::Hold},
                                                               {"model", StaleContextFallback::Model}});
  params.read("max_std", stdGate_.maxStd);
  stdGate_.fallback = params.choice<HighStdFallback>(
      "high_std_fallback", "hold", {{"hold", HighStdFallback::Hold}, {"zero", HighStdFallback::Zero}});
  params.rejectUnknown();

  if (modelFile_.empty()) throw Error("param 'model_file' is not set (a model written by impute_dataset --model-out)");
  if (joints_.empty()) throw Error("param 'joints' is empty; list the joint names in the model's channel order");
  if (input_ == ActionSource::Float64Topics && effortTopics_.size() != joints_.size())
    throw Error("param 'effort_topics' has " + std::to_string(effortTopics_.size()) + " topics, 'joints' has " +
                std::to_string(joints_.size()) + " names; give one Float64 topic per joint");
  if (input_ == ActionSource::JointStateEffort && effortStateTopic_.empty())
    throw Error("param 'effort_state_topic' is empty (input_type joint_state needs a JointState topic)");
  if (input_ == ActionSource::Float64MultiArray && effortArrayTopic_.empty())
    throw Error("param 'effort_array_topic' is empty (input_type float64_multi_array needs a Float64MultiArray topic)");
  if (outputArrayTopic_.empty())
    throw Error("param 'output_array_topic' is empty; name the topic of the repaired group command");
  for (const std::string& name : contextExcluded)
    if (std::find(contextJoints.begin(), contextJoints.end(), name) == contextJoints.end())
      throw Error("param 'context_exclude_positions' names '" + name + "', which is not in 'context_joints' (" +
                  joined(contextJoints) + ")");
  if (!std::isnan(contextVelocityClip_) && !(contextVelocityClip_ > 0.0))
    throw Error("param 'context_velocity_clip' is " + std::to_string(contextVelocityClip_) +
                ", expected > 0 (unset: the model's, or none)");
  // the clip stays open until the model is read (unset: the model's)
  contextLayout_ = makeStateLayout(contextJoints, contextExcluded, std::numeric_limits<double>::infinity(), "context");
  contextPosition_.assign(contextJoints.size(), 0.0);
  contextVelocity_.assign(contextJoints.size(), 0.0);
  if (contextModeParam_ == ContextMode::Delayed && contextTopic_.empty())
    throw Error(
        "param 'context_mode' is 'delayed', which needs 'context_topic' (the JointState topic whose next "
        "message completes each row's transition)");
  if (!(maxContextAge_ >= 0.0))
    throw Error("param 'max_context_age' is " + std::to_string(maxContextAge_) + ", expected >= 0 (0 = any age)");
  if (!(stdGate_.maxStd >= 0.0))
    throw Error("param 'max_std' is " + std::to_string(stdGate_.maxStd) + ", expected >= 0 (0 = off)");
  if (outputCommandTopics_.empty())
    for (const std::string& joint : joints_) outputCommandTopics_.push_back("repaired/" + joint + "/command");
  if (outputCommandTopics_.size() != joints_.size())
    throw Error("param 'output_command_topics' has " + std::to_string(outputCommandTopics_.size()) +
                " topics, 'joints' has " + std::to_string(joints_.size()) + " names");
  if (!(rate_ > 0.0) || !(staleAfter_ > 0.0) || !(maxWait_ >= 0.0) || !(waitWindow_ >= 0.0) ||
      !(diagnosticsPeriod_ > 0.0) || queueSize_ < 1) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "params rate (%g), stale_after (%g), diagnostics_period (%g) and queue_size (%d) "
                  "must be positive, max_wait (%g) and wait_window (%g) non-negative",
                  rate_, staleAfter_, diagnosticsPeriod_, queueSize_, maxWait_, waitWindow_);
    throw Error(text);
  }
  effortIndex_ = JointIndex(joints_);
  contextIndex_ = JointIndex(contextLayout_.joints);
  groupCommand_ = std::make_unique<GroupCommand>(joints_);
}

bool ImputerNode::initialize() {
  const std::string ns = pnh_.getNamespace();
  if (!loadParamsOrFatal(pnh_, [this](ParamReader& params) { loadParams(params); })) return false;
  const std::size_t n = joints_.size();
  // One row per tick is too small to share: OpenBLAS worker threads would only add wake-up jitter and
  // spin on the cores the rest of the robot needs.
  openblas_set_num_threads(1);
  try {
    ROS_INFO("%s: %s", ns.c_str(), nn::kernelSummary().c_str());  // throws on a bad CORIMP_KERNEL
    const LiveModelInputs inputs{modelFile_,           joints_,          contextTopic_, contextLayout_,
                                 contextVelocityClip_, contextModeParam_};
    const ModelState model = readModelFile(modelFile_);  // read once: checked, then loaded
    const LiveModelFit fit = checkLiveModel(model, inputs);
    contextLayout_ = fit.layout;
    contextMode_ = fit.mode;
    StateContextRepair::Timing timing;
    // s_t must be as fresh as an observed channel, or as late as a late one; a row waits for s_{t+1} as long
    // as the watchdog waits for inputs.
    timing.stateFreshFor = nanosecondsOf(ros::Duration(staleAfter_));
    timing.lateStateWithin = nanosecondsOf(ros::Duration(maxWait_));
    timing.maxRowWait = nanosecondsOf(ros::Duration(1.5 / rate_));
    timing.maxStateAge = nanosecondsOf(ros::Duration(maxContextAge_));
    timing.staleFallback = staleContextFallback_;
    repair_ = std::make_unique<StateContextRepair>(loadImputer(model, modelFile_), n, contextDim(), contextMode_,
                                                   stdGate_, timing, [this](TimeNs stamp) { publishRepaired(stamp); });
  } catch (const std::exception& e) {
    ROS_FATAL("%s: cannot use model file '%s' for %zu joints: %s", ns.c_str(), modelFile_.c_str(), n, e.what());
    return false;
  }
  const Imputer& imputer = repair_->repair().imputer();
  if (!imputer.realTimeRow()) {
    ROS_WARN("%s: method '%s' has no allocation-free row path; ticks allocate (fine for tests, not for a robot)",
             ns.c_str(), imputer.name().c_str());
  }

  StepRules rules;
  rules.input = input_;
  rules.channels = n;
  rules.contextDim = contextDim();
  rules.rate = rate_;
  rules.staleAfter = nanosecondsOf(ros::Duration(staleAfter_));
  rules.maxWait = nanosecondsOf(ros::Duration(maxWait_));
  rules.waitWindow = nanosecondsOf(ros::Duration(waitWindow_));
  rules.queueSize = static_cast<std::size_t>(queueSize_);
  assembler_ = std::make_unique<StepAssembler>(rules, *repair_);
  statusNames_ = {joints_, contextTopic_, contextMode_, input_ == ActionSource::Float64MultiArray, rules.waitWindow};
  effortValues_.assign(n, 0.0);
  effortPresent_.assign(n, 0);
  loggedState_.assign(n, ChannelState::NeverReceived);
  repairedMsg_.name = joints_;
  repairedMsg_.effort.assign(n, 0.0);
  repairedMsg_.observed.assign(n, false);
  repairedMsg_.imputed.assign(n, false);
  repairedMsg_.std.assign(n, 0.0);
  repairedMsg_.model_id = modelId_;
  jointStateMsg_.name = joints_;
  jointStateMsg_.effort.assign(n, 0.0);
  arrayMsg_.data.assign(n, 0.0);

  repairedPub_ = nh_.advertise<corimp::RepairedEffort>(repairedTopic_, 10);
  jointStatePub_ = nh_.advertise<sensor_msgs::JointState>(repairedJointStateTopic_, 10);
  for (const std::string& topic : outputCommandTopics_)
    commandPubs_.push_back(nh_.advertise<std_msgs::Float64>(topic, 10));
  arrayPub_ = nh_.advertise<std_msgs::Float64MultiArray>(outputArrayTopic_, 10);
  diagnosticsPub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);

  try {
    alarm_ = std::make_unique<PollAlarm>([this] { onAlarm(); });
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", ns.c_str(), e.what());
    return false;
  }

  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  if (input_ == ActionSource::Float64Topics) {
    for (std::size_t j = 0; j < n; ++j) {
      subscribers_.push_back(nh_.subscribe<std_msgs::Float64>(
          effortTopics_[j], queueSize_, [this, j](const std_msgs::Float64::ConstPtr& msg) { effortCallback(msg, j); },
          ros::VoidConstPtr(), hints));
    }
  } else if (input_ == ActionSource::Float64MultiArray) {
    subscribers_.push_back(
        nh_.subscribe(effortArrayTopic_, queueSize_, &ImputerNode::groupCommandCallback, this, hints));
  } else {
    subscribers_.push_back(
        nh_.subscribe(effortStateTopic_, queueSize_, &ImputerNode::effortStateCallback, this, hints));
  }
  if (!contextTopic_.empty() && !contextFromEffortMessage()) {
    // The stamp order check must see every message: in a queue of one, a late older state arriving right after
    // the newest one would replace it unseen. Each message only refills the context row.
    const int contextQueue = std::max(queueSize_, 10);
    subscribers_.push_back(nh_.subscribe(contextTopic_, contextQueue, &ImputerNode::contextCallback, this, hints));
  }
  diagnosticsTimer_ =
      nh_.createWallTimer(ros::WallDuration(diagnosticsPeriod_), &ImputerNode::publishDiagnostics, this);

  const std::string source = input_ == ActionSource::Float64Topics       ? std::to_string(n) + " Float64 topics"
                             : input_ == ActionSource::Float64MultiArray ? "Float64MultiArray " + effortArrayTopic_
                                                                         : effortStateTopic_;
  const std::string gate = stdGate_.maxStd > 0.0
                               ? "max_std " + std::to_string(stdGate_.maxStd) + " (then " +
                                     (stdGate_.fallback == HighStdFallback::Zero ? "zero" : "hold") + ")"
                           : imputer.givesStd() ? "std published, no max_std"
                                                : "no std (model gives none)";
  ROS_INFO(
      "%s: repairing %zu joints (%s) from %s with model %s (method %s), context_mode %s, %s, rate %g Hz, "
      "stale_after %g s, max_wait %g s, wait_window %g s",
      ns.c_str(), n, joined(joints_).c_str(), source.c_str(), modelFile_.c_str(), imputer.name().c_str(),
      toString(contextMode_), gate.c_str(), rate_, staleAfter_, maxWait_, waitWindow_);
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
  if (contextFromEffortMessage()) takeContext(now, *msg);
  const std::vector<int>& effortIndex = effortIndex_.of(msg->name);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const int k = effortIndex[j];
    effortPresent_[j] = k >= 0 && static_cast<std::size_t>(k) < msg->effort.size();
    effortValues_[j] = effortPresent_[j] ? msg->effort[k] : 0.0;
  }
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
      nextBadGroupLog_ = wall + ros::WallDuration(diagnosticsPeriod_);
      ROS_ERROR("%s: dropped a Float64MultiArray on '%s' (%llu so far): %s", pnh_.getNamespace().c_str(),
                effortArrayTopic_.c_str(), static_cast<unsigned long long>(badGroupCommands_), e.what());
    }
    return;
  }
  follow(now, assembler_->onGroupCommand(now, groupCommand_->values(), groupCommand_->present()));
}

bool ImputerNode::contextFromEffortMessage() const {
  return input_ == ActionSource::JointStateEffort && !contextTopic_.empty() && contextTopic_ == effortStateTopic_;
}

void ImputerNode::contextCallback(const sensor_msgs::JointState::ConstPtr& msg) { takeContext(streamNow(), *msg); }

void ImputerNode::takeContext(StreamTime now, const sensor_msgs::JointState& msg) {
  // bag_to_hdf5's observation layout; a joint or field the message lacks (or NaN) keeps its last value, as the
  // converter keeps it (0 before any): a joint a dropper left out of its message has not gone to 0
  const auto writeRow = [this, &msg](Eigen::Ref<RowVectorF> row) {
    const std::vector<int>& contextIndex = contextIndex_.of(msg.name);
    const auto field = [](const std::vector<double>& values, int k, double& last) {
      if (k >= 0 && static_cast<std::size_t>(k) < values.size() && std::isfinite(values[k])) last = values[k];
    };
    for (std::size_t i = 0; i < contextPosition_.size(); ++i) {
      field(msg.position, contextIndex[i], contextPosition_[i]);
      field(msg.velocity, contextIndex[i], contextVelocity_[i]);
    }
    contextLayout_.encode(contextPosition_.data(), contextVelocity_.data(), row.data());
  };
  follow(now, assembler_->onState(now, nanosecondsOf(msg.header.stamp), writeRow));
}

void ImputerNode::onAlarm() {
  const StreamTime now = streamNow();
  follow(now, assembler_->onDeadline(now));
}

std::size_t ImputerNode::contextDim() const {
  return contextTopic_.empty() ? 0 : static_cast<std::size_t>(contextLayout_.width());
}

void ImputerNode::publishRepaired(TimeNs stamp) {
  const LiveRepair& repair = repair_->repair();
  const std::vector<double>& effort = repair.effort();
  const std::size_t n = joints_.size();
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
    ROS_WARN("%s: no message on context_topic '%s' yet; until one arrives %s", ns.c_str(), contextTopic_.c_str(),
             contextMode_ == ContextMode::Delayed ? "the missing channels hold their last value"
                                                  : "the model repairs with a zero context");
  }
  const ChannelBuffer& buffer = assembler_->buffer();
  bool changed = false;
  for (std::size_t j = 0; j < joints_.size() && !changed; ++j) changed = buffer.state(j) != loggedState_[j];
  if (changed) {
    // One line per tick that changed something; building it allocates, which only state changes pay for.
    std::vector<std::string> missing, recovered;
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const ChannelState state = buffer.state(j);
      if (state == loggedState_[j]) continue;
      if (state == ChannelState::Fresh) {
        recovered.push_back(joints_[j]);
      } else if (state != ChannelState::NeverReceived) {
        missing.push_back(joints_[j] + " (" + toString(state) + ")");
      }
      loggedState_[j] = state;
    }
    if (!missing.empty()) ROS_WARN("%s: missing, now repaired: %s", ns.c_str(), joined(missing, ", ").c_str());
    if (!recovered.empty()) ROS_INFO("%s: observed again: %s", ns.c_str(), joined(recovered, ", ").c_str());
    nextStateLog_ = now + ros::WallDuration(diagnosticsPeriod_);
  }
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
  status.hardware_id = modelId_;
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
