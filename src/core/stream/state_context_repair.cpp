#include "corimp/stream/state_context_repair.h"

namespace corimp {
namespace {

std::size_t modelContextDim(std::size_t stateDim, ContextMode mode) {
  return mode == ContextMode::Delayed ? 2 * stateDim : stateDim;
}

}  // namespace

StateContextRepair::StateContextRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t stateDim,
                                       ContextMode mode, const StdGate& gate, const Timing& timing,
                                       std::function<void(TimeNs tick)> onRepaired)
    : repair_(std::move(imputer), channels, modelContextDim(stateDim, mode), gate),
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
  if (mode_ != ContextMode::Delayed || waiting_ == 0) return;
  // Every waiting row shares s_t (a state arrival empties the queue), and this is the state after it.
  const Eigen::Index s = state_.size();
  Eigen::Ref<RowVectorF> context = repair_.context();
  context.head(s) = waitingState_;
  context.tail(s) = state_;
  while (waiting_ > 0) {
    const WaitingRow& row = rows_[first_];
    repair_.repair(row.values, row.observed);
    first_ = (first_ + 1) % kMaxWaiting;
    --waiting_;
    onRepaired_(row.tick);
  }
}

void StateContextRepair::onTick(const std::vector<double>& values, const std::vector<std::uint8_t>& observed,
                                TimeNs now) {
  if (mode_ == ContextMode::Causal) {
    repair_.context() = state_;
    repair_.repair(values, observed);
    onRepaired_(now);
    return;
  }
  const bool fresh = stateSeen_ && now - stateTime_ <= timing_.stateFreshFor;
  if (!fresh) {
    // No s_t for this tick, so the state that came after the waiting rows' s_t (if any) was lost too.
    while (waiting_ > 0) expireOldest();
    repair_.holdMissing(values, observed, kNoTransition);
    onRepaired_(now);
    return;
  }
  if (waiting_ == kMaxWaiting) expireOldest();
  if (waiting_ == 0) waitingState_ = state_;
  WaitingRow& row = rows_[(first_ + waiting_) % kMaxWaiting];
  row.values = values;  // same size: copies without allocating
  row.observed = observed;
  row.tick = now;
  ++waiting_;
}

void StateContextRepair::expire(TimeNs now) {
  while (waiting_ > 0 && now - rows_[first_].tick >= timing_.maxRowWait) expireOldest();
}

void StateContextRepair::expireOldest() {
  const WaitingRow& row = rows_[first_];
  repair_.holdMissing(row.values, row.observed, kNoTransition);
  first_ = (first_ + 1) % kMaxWaiting;
  --waiting_;
  onRepaired_(row.tick);
}

}  // namespace corimp
