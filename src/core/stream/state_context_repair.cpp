#include "corimp/stream/state_context_repair.h"

namespace corimp {
namespace {

std::size_t modelContextDim(std::size_t stateDim, ContextMode mode) {
  return mode == ContextMode::Delayed ? 2 * stateDim : stateDim;
}

}  // namespace

const char* toString(ContextMode mode) { return mode == ContextMode::Delayed ? "delayed" : "causal"; }

StateContextRepair::StateContextRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t stateDim,
                                       ContextMode mode, const StdGate& gate, const Timing& timing,
                                       std::function<void(TimeNs stamp)> onRepaired)
    : nextStep_(mode == ContextMode::Delayed && imputer && imputer->windowLookahead() > 0),
      repair_(std::move(imputer), channels, nextStep_ ? stateDim : modelContextDim(stateDim, mode), gate),
      mode_(mode),
      timing_(timing),
      onRepaired_(std::move(onRepaired)),
      state_(RowVectorF::Zero(static_cast<Eigen::Index>(stateDim))),
      waitingState_(RowVectorF::Zero(static_cast<Eigen::Index>(stateDim))) {
  for (WaitingRow& row : rows_) {
    row.values.assign(channels, 0.0);
    row.observed.assign(channels, 0);
  }
}

void StateContextRepair::onState(TimeNs now) {
  stateSeen_ = true;
  stateTime_ = now;
  if (mode_ != ContextMode::Delayed || nextStep_) return;  // the state waits for the tick
  expire(now);  // a row past maxRowWait lost its s_{t+1}: this state is a later one
  // This is s_{t+1} of the rows with s_t (they share it, and come first).
  const Eigen::Index s = state_.size();
  Eigen::Ref<RowVectorF> context = repair_.context();
  context.head(s) = waitingState_;
  context.tail(s) = state_;
  while (waiting_ > 0 && oldest().hasState) {
    repair_.repair(oldest().values, oldest().observed);
    handOnOldest();
  }
  // And the s_t of the rows that had none, if it came soon enough after their tick.
  while (waiting_ > 0 && now - oldest().tick > timing_.lateStateWithin) expireOldest();
  for (std::size_t k = 0; k < waiting_; ++k) rows_[(first_ + k) % kMaxWaiting].hasState = true;
  if (waiting_ > 0) waitingState_ = state_;
}

void StateContextRepair::onTick(const std::vector<double>& values, const std::vector<std::uint8_t>& observed,
                                TimeNs now, TimeNs stamp) {
  if (stamp == kStampIsTick) stamp = now;
  if (mode_ == ContextMode::Causal) {
    const bool stale = stateSeen_ && timing_.maxStateAge > 0 && now - stateTime_ > timing_.maxStateAge &&
                       timing_.staleFallback != StaleContextFallback::Model;
    if (stale) {
      repair_.holdMissing(values, observed, kStaleContext, timing_.staleFallback == StaleContextFallback::Zero);
    } else {
      repair_.context() = state_;
      repair_.repair(values, observed);
    }
    onRepaired_(stamp);
    return;
  }
  expire(now);
  if (nextStep_) {
    // the waiting row, with this tick as its next step; then this row waits for its own, with the latest state
    if (waiting_ > 0) {
      repair_.context() = waitingState_;
      repair_.repairWithNext(oldest().values, oldest().observed, values, observed, state_);
      handOnOldest();
    }
    waitingState_ = state_;
    queueRow(values, observed, now, stamp, true);
    return;
  }
  if (waiting_ == kMaxWaiting) expireOldest();
  // A fresh state is the s_t of every waiting row too: a state arriving after their tick would have
  // completed them (or given them their s_t), so theirs is this one.
  const bool fresh = stateSeen_ && now - stateTime_ <= timing_.stateFreshFor;
  if (fresh) waitingState_ = state_;
  queueRow(values, observed, now, stamp, fresh);
}

void StateContextRepair::queueRow(const std::vector<double>& values, const std::vector<std::uint8_t>& observed,
                                  TimeNs tick, TimeNs stamp, bool hasState) {
  WaitingRow& row = rows_[(first_ + waiting_) % kMaxWaiting];
  row.values = values;  // same size: copies without allocating
  row.observed = observed;
  row.tick = tick;
  row.stamp = stamp;
  row.hasState = hasState;
  ++waiting_;
}

void StateContextRepair::handOnOldest() {
  const TimeNs stamp = oldest().stamp;
  first_ = (first_ + 1) % kMaxWaiting;
  --waiting_;
  onRepaired_(stamp);
}

void StateContextRepair::expire(TimeNs now) {
  while (waiting_ > 0 && now - oldest().tick >= timing_.maxRowWait) expireOldest();
}

void StateContextRepair::clockWentBack(TimeNs now) {
  while (waiting_ > 0) expireOldest();
  stateTime_ = now - timing_.stateFreshFor - 1;
}

void StateContextRepair::expireOldest() {
  const WaitingRow& row = oldest();
  if (nextStep_) {
    repair_.context() = waitingState_;  // its next step did not come: the past alone
    repair_.repair(row.values, row.observed);
  } else {
    repair_.holdMissing(row.values, row.observed, kNoTransition);
  }
  handOnOldest();
}

}  // namespace corimp
