#pragma once
// What happened to the live repair's inputs between two /diagnostics statuses: counters bumped on the tick
// path without allocating, turned into one status line per diagnostics period.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/stream/channel_buffer.h"
#include "corimp/stream/time_ns.h"

namespace corimp {

/// \brief How a message's header stamp compares with the newest stamp accepted before it.
enum class StampOrder : std::uint8_t {
  InOrder,     ///< later, or unstamped (0), or the first
  Duplicate,   ///< the same stamp (a sim clock coarser than the rate gives these too)
  OutOfOrder,  ///< earlier: an older message that arrived late; the node ignores it
  ClockJump,   ///< earlier by more than kStampJump: the sender's clock went back; taken, the order restarts
};

/// an earlier stamp by more than this is a clock that went back (a looping bag), not a late message
constexpr TimeNs kStampJump = 1000000000;

/// `stamp` against `newest` (the newest accepted so far, 0 = none)
StampOrder stampOrder(TimeNs stamp, TimeNs newest);

/// \brief Counters of one diagnostics period of the live repair node.
class RepairEvents {
 public:
  explicit RepairEvents(std::size_t channels);

  /// \name Real-Time Safe Functions
  ///@{
  /// a message arrived on effort channel `channel`
  void message(std::size_t channel) { ++messages_[channel]; }
  /// a message arrived on the context topic
  void contextMessage(StampOrder order);
  /// a tick with these channel states; `withoutInput`: the watchdog's (nothing arrived); `contextAge`: how old
  /// the context was (-1 if none has arrived)
  void tick(const std::vector<ChannelState>& state, bool withoutInput, TimeNs contextAge);
  /// a row was published with these FallbackCause bits (0: none); in context_mode delayed a period after its tick
  void repaired(std::uint8_t fallbackCauses);
  /// the node's clock went back by `by`
  void clockJumpedBack(TimeNs by);
  ///@}

  /// Starts the next period.
  void reset();

  /// One line saying what happened this period ("all channels observed" if nothing did), items separated by
  /// "; ". `warn` is set unless the period was clean (duplicate stamps alone are no warning: a sim clock
  /// coarser than the control rate stamps consecutive states alike). A context older than `staleContext` at
  /// a tick is stale.
  std::string describe(const std::vector<std::string>& joints, const std::string& contextTopic, TimeNs staleContext,
                       bool& warn) const;

  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t ticksWithoutInput() const { return ticksWithoutInput_; }
  std::uint64_t clockJumps() const { return clockJumps_; }
  std::uint64_t contextOutOfOrder() const { return contextOutOfOrder_; }
  std::uint64_t contextDuplicates() const { return contextDuplicates_; }
  /// oldest context a tick used, in seconds (-1: no context at any tick)
  double contextAgeMax() const { return contextAgeMax_ < 0 ? -1.0 : static_cast<double>(contextAgeMax_) * 1e-9; }
  /// messages per tick on `channel` (0 before any tick)
  double messagesPerTick(std::size_t channel) const;

 private:
  std::vector<std::uint64_t> missing_;    ///< per channel: ticks it was missing
  std::vector<ChannelState> missingWhy_;  ///< per channel: why, at the last of them
  std::vector<std::uint64_t> messages_;   ///< per channel: messages
  std::uint64_t ticks_ = 0;
  std::uint64_t ticksWithoutInput_ = 0;
  std::uint64_t fallbackTicks_ = 0;
  std::uint8_t fallbackCauses_ = 0;  ///< every cause seen this period
  std::uint64_t contextMessages_ = 0;
  std::uint64_t contextOutOfOrder_ = 0;
  std::uint64_t contextDuplicates_ = 0;
  std::uint64_t contextMissingTicks_ = 0;  ///< ticks without any context yet
  std::uint64_t clockJumps_ = 0;
  TimeNs clockJumpBy_ = 0;  ///< the largest jump
  TimeNs contextAgeMax_ = -1;
};

}  // namespace corimp
