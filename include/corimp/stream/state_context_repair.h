#pragma once
// When the live repair runs and which state it sees: at the tick with the latest state s_t (causal), or
// one control period later with the transition (s_t, s_{t+1}) once the next state has arrived (delayed).

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "corimp/stream/live_repair.h"
#include "corimp/stream/time_ns.h"

namespace corimp {

/// \brief imputer_node's context_mode: what the model sees of the robot's state.
enum class ContextMode : std::uint8_t {
  Causal,   ///< s_t, the latest state at the tick; the row is published at the tick
  Delayed,  ///< (s_t, s_{t+1}); the row is published when s_{t+1} arrives, one control period late
};

/// causal or delayed, as imputer_node's context_mode and its /diagnostics name the mode
const char* toString(ContextMode mode);

/// \brief What a causal row whose latest state is older than Timing::maxStateAge gets instead of the model's
/// repair from that state (which, the robot having moved on, is worse than zero-fill in the fault campaign).
enum class StaleContextFallback : std::uint8_t {
  Model,  ///< the model's repair all the same
  Hold,   ///< every missing channel holds its last observed value
  Zero,   ///< every missing channel is 0.0
};

/// \brief LiveRepair fed with the robot's state as its context, in either ContextMode.
///
/// The caller writes each state message into state() and calls onState(), and gives every tick's inputs
/// to onTick(). Each repaired row is handed to `onRepaired(stamp)` while repair() holds its results, in tick
/// order; the stamp is the one its tick was given (the input step's own stamp, which derived data carries by ROS
/// convention), by default the tick time.
///
/// causal: the tick's row is repaired at once, the latest state as context (zeros until one arrives); if that
/// state is older than `maxStateAge`, the missing channels get the StaleContextFallback instead (fallback
/// kStaleContext).
///
/// delayed, with a model that reads the step after the row (Imputer::windowLookahead() 1, corimp_seq fitted with
/// --time-view next_step): each tick's context is the latest state, as in causal mode, and its row waits for the
/// next tick, whose inputs and state the model also sees; a row whose next tick has not come `maxRowWait` after its
/// own is repaired from the past alone (no fallback: the model's repair without the step after).
///
/// delayed, with a transition model (corimp_ctx fitted with --context transition):
/// - a tick's s_t is the latest state if it arrived within `stateFreshFor` before the tick, or else the next
///   one if it arrives within `lateStateWithin` after it (a state overtaken by its step's efforts on another
///   connection); several ticks of one step (a channel that came after max_wait) share it;
/// - s_{t+1} is the state after s_t: when it arrives, every row waiting with s_t is repaired with
///   (s_t, s_{t+1}) and handed on, and it becomes the s_t of the rows waiting for a late one;
/// - a row whose s_t or s_{t+1} does not come (lost, or later than that) is handed on with every missing
///   channel holding its last value (fallback kNoTransition) once that is clear: when a state arrives too
///   late to be its s_t, or `maxRowWait` after its tick (at the next state, tick or expire(), which the
///   caller's timer calls).
class StateContextRepair {
 public:
  /// the delayed mode's time limits, in the caller's clock
  struct Timing {
    TimeNs stateFreshFor = 0;    ///< a state older than this at a tick is not that tick's s_t
    TimeNs lateStateWithin = 0;  ///< a state this soon after a tick without a fresh one is its s_t
    TimeNs maxRowWait = 0;       ///< a row waiting longer than this for s_{t+1} is handed on with the fallback
    TimeNs maxStateAge = 0;      ///< causal: a state older than this is not repaired from (0 = any age)
    StaleContextFallback staleFallback = StaleContextFallback::Model;  ///< causal: what such a row gets
  };

  /// A LiveRepair of `imputer` for `channels` action dims whose context is `stateDim` columns (causal, and
  /// delayed with a next-step model) or 2 x `stateDim` (delayed: s_t then s_{t+1}). Throws Error as LiveRepair
  /// does.
  StateContextRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t stateDim, ContextMode mode,
                     const StdGate& gate, const Timing& timing, std::function<void(TimeNs stamp)> onRepaired);

  /// onTick's stamp when the row is to carry its tick time (an input without a stamp of its own)
  static constexpr TimeNs kStampIsTick = -1;

  ContextMode mode() const { return mode_; }
  /// the repair of the row last handed to onRepaired
  const LiveRepair& repair() const { return repair_; }
  /// rows waiting for their s_{t+1}
  std::size_t waiting() const { return waiting_; }

  /// \name Real-Time Safe Functions (for imputers whose realTimeRow() is true)
  ///@{
  /// where the caller writes each state message (stateDim columns) before onState()
  Eigen::Ref<RowVectorF> state() { return state_; }
  /// a state message has been written into state() at `now`
  void onState(TimeNs now);
  /// a tick at `now` with these inputs (as LiveRepair::repair takes them); its row is handed on with `stamp`
  /// (kStampIsTick: `now`). Every timing rule runs on `now`: a stamp is the sender's clock, not the receipt time.
  void onTick(const std::vector<double>& values, const std::vector<std::uint8_t>& observed, TimeNs now,
              TimeNs stamp = kStampIsTick);
  /// publishes, with the fallback, the rows that have waited maxRowWait by `now`
  void expire(TimeNs now);
  /// The caller's clock went back to `now`: the waiting rows are handed on with the fallback (their wait can no
  /// longer be measured), and the latest state is no tick's fresh s_t any more.
  void clockWentBack(TimeNs now);
  ///@}

 private:
  /// \brief A delayed row: the tick's inputs, kept until s_{t+1} arrives.
  struct WaitingRow {
    std::vector<double> values;
    std::vector<std::uint8_t> observed;
    TimeNs tick = 0;
    TimeNs stamp = 0;       ///< what onRepaired is given
    bool hasState = false;  ///< its s_t has arrived (and is waitingState_); else the next state may be it
  };
  /// one tick of one step plus late ticks of it; more wait only if max_wait is far below the jitter
  static constexpr std::size_t kMaxWaiting = 4;

  /// hands on the oldest waiting row with the fallback (a next-step model: repaired from the past alone)
  void expireOldest();
  /// the oldest waiting row leaves the queue, and its repair (in repair_) goes to onRepaired
  void handOnOldest();
  /// a tick's row waits, with its s_t (`hasState`) or without
  void queueRow(const std::vector<double>& values, const std::vector<std::uint8_t>& observed, TimeNs tick, TimeNs stamp,
                bool hasState);
  /// the oldest waiting row
  WaitingRow& oldest() { return rows_[first_]; }

  /// delayed mode with a model that reads the step after the row (windowLookahead(): corimp_seq fitted with
  /// --time-view next_step): a row waits for the next tick, its context is the state at its own tick
  bool nextStep_;
  LiveRepair repair_;
  ContextMode mode_;
  Timing timing_;
  std::function<void(TimeNs)> onRepaired_;
  RowVectorF state_;  ///< the latest state message
  TimeNs stateTime_ = 0;
  bool stateSeen_ = false;
  RowVectorF waitingState_;  ///< s_t of the waiting rows that have one (state_ moves on to s_{t+1})
  /// ring, oldest at first_; rows with s_t come before those still waiting for it, and all share the same s_t
  std::array<WaitingRow, kMaxWaiting> rows_;
  std::size_t first_ = 0;
  std::size_t waiting_ = 0;
};

}  // namespace corimp
