#include "corimp/stream/step_assembler.h"

#include <algorithm>
#include <cmath>

namespace corimp {

StepAssembler::StepAssembler(const StepRules& rules, StateContextRepair& repair)
    : rules_(rules),
      period_(nanoseconds(1.0 / rules.rate)),
      afterInput_(nanoseconds(1.5 / rules.rate)),
      copyWithin_(nanoseconds(0.5 / rules.rate)),
      repair_(repair),
      buffer_(rules.channels, rules.staleAfter, rules.queueSize, rules.maxWait),
      events_(rules.channels),
      values_(rules.channels, 0.0),
      observed_(rules.channels, 0),
      state_(rules.channels, ChannelState::NeverReceived),
      missingTicks_(rules.channels, 0),
      lastContext_(RowVectorF::Zero(static_cast<Eigen::Index>(rules.contextDim))),
      lastGroupValues_(rules.channels, 0.0),
      lastGroupPresent_(rules.channels, 0) {}

bool StepAssembler::begin(StreamTime now, StepWakeups& wakeups) {
  if (lastNow_ == 0 || now.ros >= lastNow_) {
    lastNow_ = now.ros;
    return false;
  }
  // Every receipt time and the watchdog's deadline are now in the future: channels would stay fresh, and the
  // watchdog silent, until the clock caught up (never, with a bag looping faster than that). The max_wait
  // window runs on the steady clock.
  wakeups.clockWentBackBy = lastNow_ - now.ros;
  lastNow_ = now.ros;
  events_.clockJumpedBack(wakeups.clockWentBackBy);
  buffer_.clockWentBack(now.ros);
  repair_.clockWentBack(now.ros);
  newestContextStamp_ = 0;
  contextReceived_ = now.ros;
  watchdogDue_ = now.ros + afterInput_;
  wakeups.watchdogAt = watchdogDue_;
  return true;
}

StepWakeups StepAssembler::onEffort(StreamTime now, std::size_t channel, double value) {
  StepWakeups wakeups;
  begin(now, wakeups);
  lastArrival_ = now.steady;
  const Arrival arrival = buffer_.update(channel, value, now.ros);
  events_.message(channel);
  // A late value belongs to the tick that went out without it. A storming channel's messages say nothing about
  // where a step begins or ends: were they to open the max_wait window, or complete a step on their own, the
  // node would tick several times a step.
  if (arrival == Arrival::Late || buffer_.storming(channel)) return wakeups;
  onArrival(now, wakeups);
  tickCompleteSteps(now, wakeups);
  return wakeups;
}

StepWakeups StepAssembler::onGroupCommand(StreamTime now, const std::vector<double>& values,
                                          const std::vector<std::uint8_t>& present) {
  StepWakeups wakeups;
  begin(now, wakeups);
  // A copy of the last array within half a control period (a sender repeating itself, a storm) is no new step, as a
  // storming Float64 channel's messages are none: each copy would tick the node once. The same values a period later
  // are a step that holds its command. Half a period of the steady clock: sim time moves in steps of its own
  // (rosbag play's 1 ms), so copies on either side of one would pass for two steps.
  bool copy = groupCommandSeen_ && now.steady - lastGroupCommand_ < copyWithin_ && present == lastGroupPresent_;
  const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };  // NaN: missing
  for (std::size_t j = 0; copy && j < values.size(); ++j) copy = !present[j] || same(values[j], lastGroupValues_[j]);
  groupCommandSeen_ = true;
  lastGroupCommand_ = now.steady;
  std::copy(values.begin(), values.end(), lastGroupValues_.begin());
  std::copy(present.begin(), present.end(), lastGroupPresent_.begin());
  if (copy) {
    ++repeatedGroupCommands_;
    return wakeups;
  }
  lastArrival_ = now.steady;
  putRow(now, values, present);
  groupCommandsPending_ = std::min(groupCommandsPending_ + 1, static_cast<int>(rules_.queueSize));
  onArrival(now, wakeups);
  tickCompleteSteps(now, wakeups);
  return wakeups;
}

StepWakeups StepAssembler::onJointState(StreamTime now, const std::vector<double>& values,
                                        const std::vector<std::uint8_t>& present, TimeNs stamp) {
  StepWakeups wakeups;
  begin(now, wakeups);
  lastArrival_ = now.steady;
  putRow(now, values, present);
  onArrival(now, wakeups);
  tick(now.ros, wakeups, false, false, stamp);
  return wakeups;
}

void StepAssembler::putRow(StreamTime now, const std::vector<double>& values,
                           const std::vector<std::uint8_t>& present) {
  for (std::size_t j = 0; j < rules_.channels; ++j) {
    if (present[j]) {
      buffer_.update(j, values[j], now.ros);
      events_.message(j);
    } else {
      buffer_.markAbsent(j, now.ros);
    }
  }
}

bool StepAssembler::acceptState(StreamTime now, TimeNs stamp) {
  lastOrder_ = stampOrder(stamp, newestContextStamp_);
  events_.contextMessage(lastOrder_);
  // an older state that arrived late would take the repair back to it
  if (lastOrder_ == StampOrder::OutOfOrder) return false;
  if (stamp != 0) newestContextStamp_ = stamp;
  contextReceived_ = now.ros;
  if (repair_.mode() == ContextMode::Delayed) lastArrival_ = now.steady;  // delayed rows go out now
  contextSeen_ = true;
  return true;
}

void StepAssembler::takeState(StreamTime now, StepWakeups& wakeups) {
  // A copy of the last state (same stamp, same values: a sender repeating itself, a storm) is no next step's
  // state; arriving after this step's tick, it would let the next step tick before its own state. The same
  // stamp on a new state (a sim clock coarser than the rate) is one.
  const Eigen::Ref<RowVectorF> state = repair_.state();
  const bool copy = lastOrder_ == StampOrder::Duplicate && state == lastContext_;
  lastContext_ = state;
  if (copy) return;
  repair_.onState(now.ros);
  contextPending_ = std::min(contextPending_ + 1, static_cast<int>(rules_.queueSize));
  ++contextSinceTick_;
  // the commands of this step came first and waited for it
  if (stepPending_ && stepsWaitForContext()) tickCompleteSteps(now, wakeups);
}

void StepAssembler::onArrival(StreamTime now, StepWakeups& wakeups) {
  if (stepPending_) return;
  stepPending_ = true;
  if (stepsWaitForContext()) {
    // a wait on the transport: the steady clock, also under use_sim_time, where a deadline in ROS time could not
    // end before the next /clock message (a whole step at a clock as fast as the rate)
    windowEnd_ = now.steady + rules_.maxWait;
    wakeups.windowEndsAt = windowEnd_;
  }
}

void StepAssembler::tickCompleteSteps(StreamTime now, StepWakeups& wakeups) {
  // a sender catching up delivers two steps at once: both are ticked, in order (each tick takes a value of
  // every channel that has one, so at most queue_size of them)
  while (stepComplete(now.ros)) tick(now.ros, wakeups);
  if (buffer_.anyQueued() || groupCommandsPending_ > 0) onArrival(now, wakeups);  // the next step has begun
}

bool StepAssembler::stepComplete(TimeNs now) const {
  if (rules_.input == ActionSource::Float64MultiArray) {
    if (groupCommandsPending_ == 0) return false;  // a group command is its whole step
  } else {
    // every live channel (one heard from within wait_window) has sent this step's value
    bool any = false;
    for (std::size_t j = 0; j < rules_.channels; ++j) {
      if (!buffer_.ready(j) && buffer_.receivedWithin(j, now, rules_.waitWindow)) return false;
      any = any || buffer_.hasValue(j);
    }
    if (!any) return false;  // storming channels alone make no step
  }
  // and a live context its state: roscpp reads the sockets in fd order, not in the order they were sent, so
  // a step's commands are often taken before the state sent ahead of them, and corimp_ctx repaired from the
  // step before's state is worse than zero-fill
  // (unless it storms: then the copies of one state stand for the next step's, and no wait would help)
  const bool contextLive = rules_.contextDim > 0 && contextSeen_ && now - contextReceived_ <= rules_.waitWindow;
  return contextPending_ > 0 || !contextLive || contextStorming_;
}

StepWakeups StepAssembler::onDeadline(StreamTime now) {
  StepWakeups wakeups;
  if (begin(now, wakeups)) return wakeups;  // the deadlines were moved to the new time
  repair_.expire(now.ros);                  // delayed rows whose s_{t+1} has not come within 1.5 / rate
  if (stepPending_) {
    if (now.steady < windowEnd_) return wakeups;
    tick(now.ros, wakeups, false, true);  // max_wait is over: the channels still missing are dropped
    if (stepsWaitForContext()) tickCompleteSteps(now, wakeups);  // steps queued behind the late one
    return wakeups;
  }
  // Before the first input the node stays silent: the model's guess from all-held zeros is no command
  // to send a robot that has not been commanded yet.
  if (ticks_ > 0 && now.ros >= watchdogDue_) {
    lastArrival_ = now.steady;
    tick(now.ros, wakeups, true);
  }
  return wakeups;
}

void StepAssembler::tick(TimeNs now, StepWakeups& wakeups, bool withoutInput, bool maxWaitOver, TimeNs stamp) {
  buffer_.take(now, maxWaitOver);
  for (std::size_t j = 0; j < rules_.channels; ++j) {
    state_[j] = buffer_.state(j);
    observed_[j] = state_[j] == ChannelState::Fresh;
    values_[j] = buffer_.value(j);
    missingTicks_[j] += observed_[j] ? 0 : 1;
  }
  ++ticks_;
  ++wakeups.ticks;
  const bool context = rules_.contextDim > 0 && contextSeen_;
  events_.tick(state_, withoutInput, context ? now - contextReceived_ : -1);
  repair_.onTick(values_, observed_, now, stamp);
  // the tick takes one state; a state per step, a repeat, and one queued for the next step are no storm
  contextPending_ = std::max(contextPending_ - 1, 0);
  groupCommandsPending_ = std::max(groupCommandsPending_ - 1, 0);
  if (contextSinceTick_ > 0 || withoutInput) contextStorming_ = contextSinceTick_ > 2 + contextPending_;
  contextSinceTick_ = 0;
  stepPending_ = false;
  // Silent inputs get a repaired command every period; 1.5 after an input's tick leaves a late step room.
  watchdogDue_ = now + (withoutInput ? period_ : afterInput_);
  wakeups.watchdogAt = watchdogDue_;
}

}  // namespace corimp
