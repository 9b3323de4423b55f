#include "corimp/ros/imputer_node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <cblas.h>
#include <diagnostic_msgs/KeyValue.h>

#include "corimp/data/error.h"
#include "corimp/data/model_file.h"
#include "corimp/data/text.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/nn/kernel.h"

namespace corimp {
namespace {

// the stream layer's clock: ros::Time and ros::Duration as whole nanoseconds (exact)
TimeNs nanosecondsOf(ros::Time time) { return static_cast<TimeNs>(time.toNSec()); }
TimeNs nanosecondsOf(ros::Duration duration) { return duration.toNSec(); }

diagnostic_msgs::KeyValue keyValue(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

diagnostic_msgs::KeyValue keyValue(const std::string& key, double value) {
  std::ostringstream text;
  text << value;
  return keyValue(key, text.str());
}

const char* toString(ContextMode mode) { return mode == ContextMode::Delayed ? "delayed" : "causal"; }

}  // namespace

ImputerNode::ImputerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void ImputerNode::loadParams(ParamReader& params) {
  params.read("model_file", modelFile_);
  params.read("joints", joints_);
  input_ = params.choice<ActionSource>("input_type", "float64",
                                       {{"float64", ActionSource::Float64Topics},
                                        {"float64_multi_array", ActionSource::Float64MultiArray},
                                        {"joint_state", ActionSource::JointStateEffort}});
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
  contextMode_ = params.choice<ContextMode>("context_mode", "causal",
                                            {{"causal", ContextMode::Causal}, {"delayed", ContextMode::Delayed}});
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
  if (contextMode_ == ContextMode::Delayed && contextTopic_.empty())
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
    // A model may record the joints it was trained on; if it does, they must be ours, in our order.
    const ModelState state = readModelFile(modelFile_);
    const auto names = state.attributes.find("joint_names");
    if (names != state.attributes.end() && names->second != joined(joints_)) {
      ROS_FATAL("%s: param 'joints' (%s) does not match the joints of model %s (%s)", ns.c_str(),
                joined(joints_).c_str(), modelFile_.c_str(), names->second.c_str());
      return false;
    }
    if (!contextLayoutMatches(state)) return false;
    // A model that takes context (corimp_ctx) must have been fitted on the columns this node builds: the
    // state s_t (causal), or s_t then s_{t+1} (delayed).
    const std::size_t stateColumns = contextDim();
    const bool delayed = contextMode_ == ContextMode::Delayed;
    const std::size_t modelColumns = delayed ? 2 * stateColumns : stateColumns;
    const auto kind = state.attributes.find("context");
    const std::string kindText = kind == state.attributes.end() ? "?" : kind->second;
    if (delayed && !state.attributes.count("context_dim")) {
      ROS_FATAL(
          "%s: context_mode 'delayed' needs a model that sees the transition (s_t, s_{t+1}), corimp_ctx fitted "
          "with --context transition; model %s (method %s) takes no context",
          ns.c_str(), modelFile_.c_str(), state.attributes.count("method") ? state.attribute("method").c_str() : "?");
      return false;
    }
    if (state.attributes.count("context_dim") && state.number("context_dim") != static_cast<double>(modelColumns)) {
      const double columns = state.number("context_dim");
      const std::string hint =
          !delayed && stateColumns > 0 && columns == 2.0 * stateColumns
              ? "That is a transition model (s_t, s_{t+1}): set context_mode delayed"
          : delayed && columns == static_cast<double>(stateColumns)
              ? "That is a state model (s_t): set context_mode causal, or fit with --context transition"
              : "Fit the model on observations of that layout (impute_dataset --context state for context_mode causal, "
                "--context transition for delayed, on a bag_to_hdf5 dataset with the same joints), or set the params "
                "to match";
      ROS_FATAL(
          "%s: model %s takes %g context columns (context '%s'), but context_mode '%s' gives it %zu: %s%zu state "
          "columns from context_topic '%s', the positions of context_joints (%s) less context_exclude_positions, "
          "then their velocities. %s",
          ns.c_str(), modelFile_.c_str(), columns, kindText.c_str(), toString(contextMode_), modelColumns,
          delayed ? "twice " : "", stateColumns, contextTopic_.c_str(), joined(contextLayout_.joints).c_str(),
          hint.c_str());
      return false;
    }
    StateContextRepair::Timing timing;
    // s_t must be as fresh as an observed channel, or as late as a late one; a row waits for s_{t+1} as long
    // as the watchdog waits for inputs.
    timing.stateFreshFor = nanosecondsOf(ros::Duration(staleAfter_));
    timing.lateStateWithin = nanosecondsOf(ros::Duration(maxWait_));
    timing.maxRowWait = nanosecondsOf(ros::Duration(1.5 / rate_));
    timing.maxStateAge = nanosecondsOf(ros::Duration(maxContextAge_));
    timing.staleFallback = staleContextFallback_;
    repair_ = std::make_unique<StateContextRepair>(loadImputer(modelFile_), n, stateColumns, contextMode_, stdGate_,
                                                   timing, [this](TimeNs stamp) { publishRepaired(stamp); });
  } catch (const std::exception& e) {
    ROS_FATAL("%s: cannot use model file '%s' for %zu joints: %s", ns.c_str(), modelFile_.c_str(), n, e.what());
    return false;
  }
  const Imputer& imputer = repair_->repair().imputer();
  if (!imputer.realTimeRow()) {
    ROS_WARN("%s: method '%s' has no allocation-free row path; ticks allocate (fine for tests, not for a robot)",
             ns.c_str(), imputer.name().c_str());
  }

  buffer_ =
      std::make_unique<ChannelBuffer>(n, nanosecondsOf(ros::Duration(staleAfter_)),
                                      static_cast<std::size_t>(queueSize_), nanosecondsOf(ros::Duration(maxWait_)));
  values_.assign(n, 0.0);
  observed_.assign(n, 0);
  state_.assign(n, ChannelState::NeverReceived);
  loggedState_.assign(n, ChannelState::NeverReceived);
  missingTicks_.assign(n, 0);
  events_ = std::make_unique<RepairEvents>(n);
  lastContext_ = RowVectorF::Zero(static_cast<Eigen::Index>(contextDim()));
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

void ImputerNode::effortCallback(const std_msgs::Float64::ConstPtr& msg, std::size_t channel) {
  const ros::Time now = ros::Time::now();
  clockWentBack(now);
  lastArrivalWall_ = ros::WallTime::now();
  const Arrival arrival = buffer_->update(channel, msg->data, nanosecondsOf(now));
  events_->message(channel);
  // A late value belongs to the tick that went out without it. A storming channel's messages say nothing about
  // where a step begins or ends: were they to open the max_wait window, or complete a step on their own, the
  // node would tick several times a step.
  if (arrival == Arrival::Late || buffer_->storming(channel)) return;
  onArrival(now);
  tickCompleteSteps(now);
}

void ImputerNode::tickCompleteSteps(ros::Time now) {
  // a sender catching up delivers two steps at once: both are ticked, in order (each tick takes a value of
  // every channel that has one, so at most queue_size of them)
  while (stepComplete(now)) tick(now);
  if (buffer_->anyQueued() || groupCommandsPending_ > 0) onArrival(now);  // the next step has begun
}

bool ImputerNode::stepComplete(ros::Time now) const {
  if (input_ == ActionSource::Float64MultiArray) {
    if (groupCommandsPending_ == 0) return false;  // a group command is its whole step
  } else {
    // every live channel (one heard from within wait_window) has sent this step's value
    const TimeNs live = nanosecondsOf(ros::Duration(waitWindow_));
    bool any = false;
    for (std::size_t j = 0; j < values_.size(); ++j) {
      if (!buffer_->ready(j) && buffer_->receivedWithin(j, nanosecondsOf(now), live)) return false;
      any = any || buffer_->hasValue(j);
    }
    if (!any) return false;  // storming channels alone make no step
  }
  // and a live context its state: roscpp reads the sockets in fd order, not in the order they were sent, so
  // a step's commands are often taken before the state sent ahead of them, and corimp_ctx repaired from the
  // step before's state is worse than zero-fill
  // (unless it storms: then the copies of one state stand for the next step's, and no wait would help)
  const bool contextLive = contextDim() > 0 && contextSeen_ && now - contextReceived_ <= ros::Duration(waitWindow_);
  return contextPending_ > 0 || !contextLive || contextStorming_;
}

std::size_t ImputerNode::contextDim() const {
  return contextTopic_.empty() ? 0 : static_cast<std::size_t>(contextLayout_.width());
}

bool ImputerNode::contextLayoutMatches(const ModelState& model) {
  const auto recorded = model.attributes.find("state_layout");
  const StateLayout* fitted = nullptr;
  StateLayout modelLayout;
  if (recorded != model.attributes.end() && !contextTopic_.empty()) {
    modelLayout = parseStateLayout(recorded->second, modelFile_);
    fitted = &modelLayout;
  }
  contextLayout_.velocity_clip = !std::isnan(contextVelocityClip_) ? contextVelocityClip_
                                 : fitted                          ? fitted->velocity_clip
                                                                   : std::numeric_limits<double>::infinity();
  if (!fitted) return true;
  const std::string difference = firstDifference(*fitted, "model " + modelFile_ + "'s states", contextLayout_,
                                                 "this node's (params context_joints, "
                                                 "context_exclude_positions, context_velocity_clip)");
  if (difference.empty()) return true;
  ROS_FATAL("%s: the model was fitted on states laid out otherwise than this node lays out context_topic '%s': %s",
            pnh_.getNamespace().c_str(), contextTopic_.c_str(), difference.c_str());
  return false;
}

void ImputerNode::effortStateCallback(const sensor_msgs::JointState::ConstPtr& msg) {
  const ros::Time now = ros::Time::now();
  clockWentBack(now);
  // The step's own state first, from the same message: a second subscription to the topic would be called after
  // this one, and the tick would see the state of the message before (causal: s_{t-1}; delayed: (s_{t-1}, s_t)).
  if (contextFromEffortMessage()) contextCallback(msg);
  lastArrivalWall_ = ros::WallTime::now();
  const std::vector<int>& effortIndex = effortIndex_.of(msg->name);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const int k = effortIndex[j];
    if (k >= 0 && static_cast<std::size_t>(k) < msg->effort.size()) {
      buffer_->update(j, msg->effort[k], nanosecondsOf(now));
      events_->message(j);
    } else {
      buffer_->markAbsent(j, nanosecondsOf(now));
    }
  }
  onArrival(now);
  // derived data carries the stamp of what it was derived from, so a replay can be matched to its source
  tick(now, false, false,
       msg->header.stamp.isZero() ? StateContextRepair::kStampIsTick : nanosecondsOf(msg->header.stamp));
}

void ImputerNode::groupCommandCallback(const std_msgs::Float64MultiArray::ConstPtr& msg) {
  const ros::Time now = ros::Time::now();
  clockWentBack(now);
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
  const std::vector<double>& values = groupCommand_->values();
  const std::vector<std::uint8_t>& present = groupCommand_->present();
  // A copy of the last array within half a control period (a sender repeating itself, a storm) is no new step, as a
  // storming Float64 channel's messages are none: each copy would tick the node once. The same values a period later
  // are a step that holds its command.
  bool copy = now - lastGroupCommand_ < ros::Duration(0.5 / rate_) && present == lastGroupPresent_;
  const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };  // NaN: missing
  for (std::size_t j = 0; copy && j < values.size(); ++j) copy = !present[j] || same(values[j], lastGroupValues_[j]);
  lastGroupCommand_ = now;
  lastGroupValues_.assign(values.begin(), values.end());  // sized once: no allocation after the first array
  lastGroupPresent_.assign(present.begin(), present.end());
  if (copy) {
    ++repeatedGroupCommands_;
    return;
  }
  lastArrivalWall_ = ros::WallTime::now();
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (present[j]) {
      buffer_->update(j, values[j], nanosecondsOf(now));
      events_->message(j);
    } else {
      buffer_->markAbsent(j, nanosecondsOf(now));
    }
  }
  groupCommandsPending_ = std::min(groupCommandsPending_ + 1, queueSize_);
  onArrival(now);
  tickCompleteSteps(now);
}

bool ImputerNode::contextFromEffortMessage() const {
  return input_ == ActionSource::JointStateEffort && !contextTopic_.empty() && contextTopic_ == effortStateTopic_;
}

void ImputerNode::contextCallback(const sensor_msgs::JointState::ConstPtr& msg) {
  const ros::Time now = ros::Time::now();
  clockWentBack(now);
  const StampOrder order = stampOrder(nanosecondsOf(msg->header.stamp), newestContextStamp_);
  events_->contextMessage(order);
  // an older state that arrived late would take the repair back to it
  if (order == StampOrder::OutOfOrder) return;
  if (!msg->header.stamp.isZero()) newestContextStamp_ = nanosecondsOf(msg->header.stamp);
  contextReceived_ = now;
  const std::vector<int>& contextIndex = contextIndex_.of(msg->name);
  // bag_to_hdf5's observation layout; a joint or field the message lacks (or NaN) keeps its last value, as the
  // converter keeps it (0 before any): a joint a dropper left out of its message has not gone to 0
  const auto field = [](const std::vector<double>& values, int k, double& last) {
    if (k >= 0 && static_cast<std::size_t>(k) < values.size() && std::isfinite(values[k])) last = values[k];
  };
  if (contextMode_ == ContextMode::Delayed) lastArrivalWall_ = ros::WallTime::now();  // delayed rows go out now
  contextSeen_ = true;
  for (std::size_t i = 0; i < contextPosition_.size(); ++i) {
    field(msg->position, contextIndex[i], contextPosition_[i]);
    field(msg->velocity, contextIndex[i], contextVelocity_[i]);
  }
  Eigen::Ref<RowVectorF> context = repair_->state();
  contextLayout_.encode(contextPosition_.data(), contextVelocity_.data(), context.data());
  // A copy of the last state (same stamp, same values: a sender repeating itself, a storm) is no next step's
  // state; arriving after this step's tick, it would let the next step tick before its own state. The same
  // stamp on a new state (a sim clock coarser than the rate) is one.
  const bool copy = order == StampOrder::Duplicate && context == lastContext_;
  lastContext_ = context;
  if (copy) return;
  repair_->onState(nanosecondsOf(now));
  contextPending_ = std::min(contextPending_ + 1, queueSize_);
  ++contextSinceTick_;
  // the commands of this step came first and waited for it
  if (stepPending_ && stepsWaitForContext()) tickCompleteSteps(now);
}

void ImputerNode::onArrival(ros::Time) {
  if (stepPending_) return;
  stepPending_ = true;
  if (stepsWaitForContext()) {
    // a wait on the transport: wall time, also under use_sim_time, where a deadline in ROS time could not
    // end before the next /clock message (a whole step at a clock as fast as the rate)
    windowEnd_ = ros::SteadyTime::now() + ros::WallDuration(maxWait_);
    alarm_->armAfter(ros::WallDuration(maxWait_));
  }
}

void ImputerNode::onAlarm() {
  const ros::Time now = ros::Time::now();
  if (clockWentBack(now)) return;       // the deadlines were moved to the new time
  repair_->expire(nanosecondsOf(now));  // delayed rows whose s_{t+1} has not come within 1.5 / rate
  if (stepPending_) {
    if (ros::SteadyTime::now() < windowEnd_) return;
    tick(now, false, true);                             // max_wait is over: the channels still missing are dropped
    if (stepsWaitForContext()) tickCompleteSteps(now);  // steps queued behind the late one
    return;
  }
  // Before the first input the node stays silent: the model's guess from all-held zeros is no command
  // to send a robot that has not been commanded yet.
  if (ticks_ > 0 && now >= watchdogDue_) {
    lastArrivalWall_ = ros::WallTime::now();
    tick(now, true);
  }
}

bool ImputerNode::clockWentBack(ros::Time now) {
  if (lastNow_.isZero() || now >= lastNow_) {
    lastNow_ = now;
    return false;
  }
  // Every receipt time and the watchdog's deadline are now in the future: channels would stay fresh, and the
  // watchdog silent, until the clock caught up (never, with a bag looping faster than that). The max_wait
  // window runs on the steady clock.
  const TimeNs by = nanosecondsOf(lastNow_) - nanosecondsOf(now);
  lastNow_ = now;
  events_->clockJumpedBack(by);
  buffer_->clockWentBack(nanosecondsOf(now));
  repair_->clockWentBack(nanosecondsOf(now));
  newestContextStamp_ = 0;
  contextReceived_ = now;
  watchdogDue_ = now + ros::Duration(1.5 / rate_);
  alarm_->armAt(watchdogDue_);
  ROS_WARN("%s: clock jumped back %.3f s; receipt times and deadlines start over", pnh_.getNamespace().c_str(),
           static_cast<double>(by) * 1e-9);
  return true;
}

void ImputerNode::tick(ros::Time now, bool withoutInput, bool maxWaitOver, TimeNs stamp) {
  const std::size_t n = joints_.size();
  buffer_->take(nanosecondsOf(now), maxWaitOver);
  for (std::size_t j = 0; j < n; ++j) {
    state_[j] = buffer_->state(j);
    observed_[j] = state_[j] == ChannelState::Fresh;
    values_[j] = buffer_->value(j);
    missingTicks_[j] += observed_[j] ? 0 : 1;
  }
  ++ticks_;
  const bool context = contextDim() > 0 && contextSeen_;
  events_->tick(state_, withoutInput, context ? nanosecondsOf(now - contextReceived_) : -1);
  repair_->onTick(values_, observed_, nanosecondsOf(now), stamp);
  // the tick takes one state; a state per step, a repeat, and one queued for the next step are no storm
  contextPending_ = std::max(contextPending_ - 1, 0);
  groupCommandsPending_ = std::max(groupCommandsPending_ - 1, 0);
  if (contextSinceTick_ > 0 || withoutInput) contextStorming_ = contextSinceTick_ > 2 + contextPending_;
  contextSinceTick_ = 0;
  stepPending_ = false;
  // Silent inputs get a repaired command every period; 1.5 after an input's tick leaves a late step room.
  watchdogDue_ = now + ros::Duration((withoutInput ? 1.0 : 1.5) / rate_);
  alarm_->armAt(watchdogDue_);
  logStateChanges();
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
  fallbackTicks_ += causes ? 1 : 0;
  highStdTicks_ += causes & kHighStd ? 1 : 0;
  noTransitionTicks_ += causes & kNoTransition ? 1 : 0;
  staleContextTicks_ += causes & kStaleContext ? 1 : 0;
  events_->repaired(causes);
  const double latency = (ros::WallTime::now() - lastArrivalWall_).toSec();
  latencySum_ += latency;
  latencyMax_ = std::max(latencyMax_, latency);
  ++latencyCount_;
  logFallbackChange();
}

void ImputerNode::logStateChanges() {
  // At most a line per diagnostics period, saying the changes since the last one: channels that flap (a
  // loaded sender, a burst) would otherwise log a line per tick, each also published on /rosout. The
  // changes in between are counted on /diagnostics.
  const ros::WallTime now = ros::WallTime::now();
  if (now < nextStateLog_) return;
  const std::string& ns = pnh_.getNamespace();
  if (!loggedNoContext_ && !contextSeen_ && contextDim() > 0) {
    loggedNoContext_ = true;
    ROS_WARN("%s: no message on context_topic '%s' yet; until one arrives %s", ns.c_str(), contextTopic_.c_str(),
             contextMode_ == ContextMode::Delayed ? "the missing channels hold their last value"
                                                  : "the model repairs with a zero context");
  }
  bool changed = false;
  for (std::size_t j = 0; j < joints_.size() && !changed; ++j) changed = state_[j] != loggedState_[j];
  if (changed) {
    // One line per tick that changed something; building it allocates, which only state changes pay for.
    std::vector<std::string> missing, recovered;
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      if (state_[j] == loggedState_[j]) continue;
      if (state_[j] == ChannelState::Fresh) {
        recovered.push_back(joints_[j]);
      } else if (state_[j] != ChannelState::NeverReceived) {
        missing.push_back(joints_[j] + " (" + toString(state_[j]) + ")");
      }
      loggedState_[j] = state_[j];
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
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus status;
  status.name = pnh_.getNamespace() + ": live repair";
  status.hardware_id = modelId_;
  // What happened since the last status, so a fault shorter than the period is still seen.
  bool warn = false;
  const std::string period = events_->describe(joints_, contextTopic_, nanosecondsOf(ros::Duration(waitWindow_)), warn);
  const bool stalled = ticks_ > 0 && events_->ticks() == 0;
  status.level =
      ticks_ == 0 || stalled || warn ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
  status.message = ticks_ == 0 ? "no tick yet" : stalled ? "no tick this period" : period;
  status.values.push_back(keyValue("ticks", static_cast<double>(ticks_)));
  status.values.push_back(keyValue("fallback ticks", static_cast<double>(fallbackTicks_)));
  status.values.push_back(keyValue("fallback ticks max_std", static_cast<double>(highStdTicks_)));
  status.values.push_back(keyValue("fallback ticks no transition", static_cast<double>(noTransitionTicks_)));
  status.values.push_back(keyValue("fallback ticks stale context", static_cast<double>(staleContextTicks_)));
  status.values.push_back(keyValue("context mode", toString(contextMode_)));
  status.values.push_back(keyValue("latency mean s", latencyCount_ ? latencySum_ / latencyCount_ : 0.0));
  status.values.push_back(keyValue("latency max s", latencyMax_));
  status.values.push_back(keyValue("ticks this period", static_cast<double>(events_->ticks())));
  status.values.push_back(keyValue("ticks without input", static_cast<double>(events_->ticksWithoutInput())));
  status.values.push_back(keyValue("clock jumps back", static_cast<double>(events_->clockJumps())));
  if (input_ == ActionSource::Float64MultiArray) {
    status.values.push_back(keyValue("bad group commands", static_cast<double>(badGroupCommands_)));
    status.values.push_back(keyValue("repeated group commands", static_cast<double>(repeatedGroupCommands_)));
  }
  if (contextDim() > 0) {
    status.values.push_back(keyValue("context age max s", events_->contextAgeMax()));
    status.values.push_back(keyValue("context out of order", static_cast<double>(events_->contextOutOfOrder())));
    status.values.push_back(keyValue("context duplicate stamps", static_cast<double>(events_->contextDuplicates())));
  }
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const double rate = ticks_ ? static_cast<double>(missingTicks_[j]) / ticks_ : 0.0;
    status.values.push_back(keyValue(joints_[j] + " drop rate", rate));
    status.values.push_back(keyValue(joints_[j] + " msgs per tick", events_->messagesPerTick(j)));
  }
  latencySum_ = latencyMax_ = 0.0;
  latencyCount_ = 0;
  events_->reset();
  array.status.push_back(status);
  diagnosticsPub_.publish(array);
}

}  // namespace corimp
