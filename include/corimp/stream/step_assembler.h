#pragma once
// When the live repair ticks, without ROS: which messages make a step, how long a step waits for its late
// channels and for its state, and what a storm, a copy, a sender catching up or a clock that goes back do to it.

#include <cstdint>
#include <vector>

#include "corimp/stream/channel_buffer.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/repair_events.h"
#include "corimp/stream/state_context_repair.h"
#include "corimp/stream/time_ns.h"

namespace corimp {

/// \brief The time of one event on the node's two clocks.
struct StreamTime {
  /// ROS time (the sim clock under use_sim_time): receipt times, staleness, the watchdog, the repair's timing
  TimeNs ros = 0;
  /// the steady clock: max_wait, a wait on the transport, which sim time neither speeds nor slows, and latency
  TimeNs steady = 0;
};

/// \brief The imputer_node params a step's rules read (config/imputer.yaml), in nanoseconds.
struct StepRules {
  ActionSource input = ActionSource::Float64Topics;  ///< input_type
  std::size_t channels = 0;                          ///< joints
  std::size_t contextDim = 0;                        ///< state columns from context_topic (0: no context)
  double rate = 100.0;                               ///< Hz: the watchdog's rate while nothing arrives
  TimeNs staleAfter = 0;
  TimeNs maxWait = 0;
  TimeNs waitWindow = 0;  ///< a channel (or the context) heard from within this is live: a step waits for it
  std::size_t queueSize = 4;
};

/// \brief What an event asks of the caller besides the repairs it has handed on.
struct StepWakeups {
  static constexpr TimeNs kUnchanged = -1;
  std::size_t ticks = 0;             ///< steps ticked by this event (each handed to the repair, in order)
  TimeNs watchdogAt = kUnchanged;    ///< ROS time at which to call onDeadline if nothing arrives before
  TimeNs windowEndsAt = kUnchanged;  ///< steady time at which to call onDeadline: the step's max_wait ends
  TimeNs clockWentBackBy = 0;        ///< ROS time went back by this much before the event (0: it did not)
};

/// \brief The live repair node's step rules: messages in, ticks of a StateContextRepair out.
///
/// The caller (imputer_node) turns each message into one call and arms its alarm as the returned StepWakeups
/// say; every call first checks whether ROS time went back. A tick happens:
/// - Float64 input: as soon as every live channel (one heard from within wait_window) has sent this step's
///   value, and so has the context if it is live (its state explains the step's commands);
/// - group command input: per array that is no copy of the last (within half a period), once a live context's
///   state has come; an array is a whole step;
/// - JointState input: at every message, its own stamp on the repaired row;
/// - when a step's max_wait (steady clock) is over: without its late channels;
/// - when nothing arrives: 1.5 periods after an input's tick, then every period (only after the first tick:
///   before it the node publishes nothing).
///
/// Two steps that arrive together (a sender catching up) are two ticks, in order (ChannelBuffer's FIFO). A
/// channel sending more messages than steps (a storm) keeps its newest value, and its messages neither begin
/// nor complete a step; a context storming likewise stops being waited for. A channel's value that comes after
/// the tick that went out without it is its value from then on (Arrival::Late). A state stamped before the
/// newest one taken is ignored, a copy of the last one (same stamp, same row) is no next step's state. If ROS
/// time goes back (a bag played with --loop), every receipt time and deadline starts over from the new time.
/// Every on...() is real-time safe: vectors are sized in the constructor.
class StepAssembler {
 public:
  /// Ticks go to `repair`, which must outlive the assembler.
  StepAssembler(const StepRules& rules, StateContextRepair& repair);

  /// \name Real-Time Safe Functions (for a repair whose model's realTimeRow() is true)
  ///@{
  /// Float64 input: `value` arrived on `channel`.
  StepWakeups onEffort(StreamTime now, std::size_t channel, double value);
  /// group command input: an array of every channel's value, `present[j]` 0 where it lacks channel j.
  StepWakeups onGroupCommand(StreamTime now, const std::vector<double>& values,
                             const std::vector<std::uint8_t>& present);
  /// JointState input: one message's efforts (`present[j]` 0 where it lacks joint j), its row stamped `stamp`.
  StepWakeups onJointState(StreamTime now, const std::vector<double>& values, const std::vector<std::uint8_t>& present,
                           TimeNs stamp);
  /// A state stamped `stamp` arrived: `write(Eigen::Ref<RowVectorF>)` writes its row (contextDim columns) for
  /// the repair, unless the state is older than the newest one taken (it is then ignored, write() is not called).
  template <class Write>
  StepWakeups onState(StreamTime now, TimeNs stamp, Write&& write) {
    StepWakeups wakeups;
    begin(now, wakeups);
    if (!acceptState(now, stamp)) return wakeups;
    write(repair_.state());
    takeState(now, wakeups);
    return wakeups;
  }
  /// The alarm rang: ticks the step whose max_wait is over, or the watchdog's tick, and expires the repair's
  /// rows that waited too long for their next state.
  StepWakeups onDeadline(StreamTime now);
  ///@}

  /// the channels' values and states at the last tick
  const ChannelBuffer& buffer() const { return buffer_; }
  /// what happened since the caller's last reset() of it
  RepairEvents& events() { return events_; }
  const RepairEvents& events() const { return events_; }
  std::uint64_t ticks() const { return ticks_; }
  /// ticks `channel` was missing at, since the start
  std::uint64_t missingTicks(std::size_t channel) const { return missingTicks_[channel]; }
  /// group commands that were copies of the last one within half a period, since the start
  std::uint64_t repeatedGroupCommands() const { return repeatedGroupCommands_; }
  /// whether a state has arrived (until then the context is zeros)
  bool contextSeen() const { return contextSeen_; }
  /// steady time of the input the next repaired row answers (its latency starts there)
  TimeNs lastArrival() const { return lastArrival_; }

 private:
  bool stepsWaitForContext() const { return rules_.input != ActionSource::JointStateEffort; }
  /// every call starts here: lastNow_, and the clock-jump rule
  bool begin(StreamTime now, StepWakeups& wakeups);
  /// whether to take a state stamped `stamp` (not an older one that arrived late)
  bool acceptState(StreamTime now, TimeNs stamp);
  /// the state just written into repair_.state() is taken (unless it copies the last)
  void takeState(StreamTime now, StepWakeups& wakeups);
  /// `values`/`present` into the buffer, one message per channel (JointState and group command inputs)
  void putRow(StreamTime now, const std::vector<double>& values, const std::vector<std::uint8_t>& present);
  /// opens the max_wait window at the first message after a tick
  void onArrival(StreamTime now, StepWakeups& wakeups);
  /// whether every live channel, and a live context, has sent this step's message (Float64, group command)
  bool stepComplete(TimeNs now) const;
  /// ticks while steps are complete, then opens the next step's window if one has begun
  void tickCompleteSteps(StreamTime now, StepWakeups& wakeups);
  void tick(TimeNs now, StepWakeups& wakeups, bool withoutInput = false, bool maxWaitOver = false,
            TimeNs stamp = StateContextRepair::kStampIsTick);

  StepRules rules_;
  TimeNs period_;      ///< 1 / rate: the watchdog's period while nothing arrives
  TimeNs afterInput_;  ///< 1.5 / rate: the watchdog's wait after an input's tick (room for a late step)
  TimeNs copyWithin_;  ///< 0.5 / rate: a group command this soon after the same one is a copy
  StateContextRepair& repair_;
  ChannelBuffer buffer_;
  RepairEvents events_;
  std::vector<double> values_;
  std::vector<std::uint8_t> observed_;
  std::vector<ChannelState> state_;  ///< this tick's state per channel
  std::vector<std::uint64_t> missingTicks_;
  std::uint64_t ticks_ = 0;

  bool stepPending_ = false;  ///< a message arrived since the last tick
  TimeNs windowEnd_ = 0;      ///< steady time the pending step ticks without its late channels
  TimeNs watchdogDue_ = 0;    ///< ROS time the watchdog ticks if nothing arrives
  TimeNs lastNow_ = 0;        ///< the latest ROS time seen: an earlier one is a clock jump
  TimeNs lastArrival_ = 0;    ///< steady time of the last input (delayed: state) message

  bool contextSeen_ = false;
  TimeNs contextReceived_ = 0;     ///< when the last state was taken
  TimeNs newestContextStamp_ = 0;  ///< header stamp of the newest state taken (0 = none)
  StampOrder lastOrder_ = StampOrder::InOrder;
  int contextPending_ = 0;        ///< states no tick has taken yet (at most queue_size)
  int contextSinceTick_ = 0;      ///< states taken since the last tick (copies aside)
  RowVectorF lastContext_;        ///< the row of the last state taken, to tell a copy
  bool contextStorming_ = false;  ///< more than two new states between the last two ticks

  int groupCommandsPending_ = 0;  ///< group commands no tick has taken yet (at most queue_size)
  std::uint64_t repeatedGroupCommands_ = 0;
  bool groupCommandSeen_ = false;
  TimeNs lastGroupCommand_ = 0;  ///< steady time of the last group command
  std::vector<double> lastGroupValues_;
  std::vector<std::uint8_t> lastGroupPresent_;
};

}  // namespace corimp
