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

/// \brief LiveRepair fed with the robot's state as its context, in either ContextMode.
///
/// The caller writes each state message into state() and calls onState(), and gives every tick's inputs
/// to onTick(). Each repaired row is handed to `onRepaired(tick time)` while repair() holds its results,
/// in tick order.
///
/// causal: the tick's row is repaired at once, the latest state as context (zeros until one arrives).
///
/// delayed (the state of a step must arrive before its commands, as in causal mode):
/// - a tick whose latest state arrived within `stateFreshFor` before it waits, with that state as s_t;
///   several ticks of one step (a channel that came after max_wait) wait together;
/// - the next state message is s_{t+1}: every waiting row is repaired with (s_t, s_{t+1}) at its arrival;
/// - a tick without a fresh state (none yet, or the last one is old: s_t was lost) has no transition: its
///   row, and any row still waiting (its s_{t+1} was lost), is published at once with every missing
///   channel held (fallback kNoTransition);
/// - so is a row still waiting `maxRowWait` after its tick (expire(), called by the caller's timer).
class StateContextRepair {
 public:
  /// the delayed mode's time limits, in the caller's clock
  struct Timing {
    TimeNs stateFreshFor = 0;  ///< a state older than this at a tick is not that tick's s_t
    TimeNs maxRowWait = 0;     ///< a row waiting longer than this for s_{t+1} is published with the fallback
  };

  /// A LiveRepair of `imputer` for `channels` action dims whose context is `stateDim` columns (causal) or
  /// 2 x `stateDim` (delayed: s_t then s_{t+1}). Throws Error as LiveRepair does.
  StateContextRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t stateDim, ContextMode mode,
                     const StdGate& gate, const Timing& timing, std::function<void(TimeNs tick)> onRepaired);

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
  /// a tick at `now` with these inputs (as LiveRepair::repair takes them)
  void onTick(const std::vector<double>& values, const std::vector<std::uint8_t>& observed, TimeNs now);
  /// publishes, with the fallback, the rows that have waited maxRowWait by `now`
  void expire(TimeNs now);
  ///@}

 private:
  /// \brief A delayed row: the tick's inputs, kept until s_{t+1} arrives.
  struct WaitingRow {
    std::vector<double> values;
    std::vector<std::uint8_t> observed;
    TimeNs tick = 0;
  };
  /// one tick of one step plus late ticks of it; more wait only if max_wait is far below the jitter
  static constexpr std::size_t kMaxWaiting = 4;

  /// publishes the oldest waiting row with the fallback
  void expireOldest();

  LiveRepair repair_;
  ContextMode mode_;
  Timing timing_;
  std::function<void(TimeNs)> onRepaired_;
  RowVectorF state_;             ///< the latest state message
  TimeNs stateTime_ = 0;
  bool stateSeen_ = false;
  RowVectorF waitingState_;      ///< s_t of the waiting rows (state_ moves on to s_{t+1})
  std::array<WaitingRow, kMaxWaiting> rows_;  ///< ring, oldest at first_
  std::size_t first_ = 0;
  std::size_t waiting_ = 0;
};

}  // namespace corimp
