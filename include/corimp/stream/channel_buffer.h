#pragma once
// The latest value of each input channel and when it arrived, so a tick can tell observed from dropped.

#include <cstdint>
#include <vector>

#include "corimp/stream/time_ns.h"

namespace corimp {

/// \brief Why a channel is (not) observed at a tick; logged once when it changes.
enum class ChannelState : std::uint8_t {
  Fresh,          ///< a finite value arrived within stale_after
  NeverReceived,  ///< nothing has arrived yet
  Stale,          ///< the last value is older than stale_after
  NonFinite,      ///< the last value was NaN or inf
  Absent,         ///< the last JointState did not carry this joint (or had no effort for it)
};

/// "fresh", "never received", "stale", "NaN/inf", "absent from JointState"
const char* toString(ChannelState state);

/// \brief Latest value and receipt time per channel, with the staleness rule of the live repair node.
///
/// A channel whose finite value arrived since the last tick (clearArrivals) is fresh, however long ago:
/// the node waited for it, and a sender preempted between two joints spreads one step's messages over more
/// than stale_after. Otherwise it is fresh while its last value is at most stale_after old.
/// Every method is real-time safe: the vectors are sized once in the constructor.
class ChannelBuffer {
 public:
  ChannelBuffer(std::size_t channels, TimeNs staleAfter);

  std::size_t size() const { return value_.size(); }

  /// \name Real-Time Safe Functions
  ///@{
  /// a message for `channel` arrived at `now` carrying `value` (NaN/inf allowed: it marks the channel missing)
  void update(std::size_t channel, double value, TimeNs now);
  /// the last JointState arrived at `now` without this channel
  void markAbsent(std::size_t channel, TimeNs now);
  /// the channel's state at `now`
  ChannelState state(std::size_t channel, TimeNs now) const;
  /// the last value received (meaningful only when state() is Fresh)
  double value(std::size_t channel) const { return value_[channel]; }
  /// whether any message for `channel` arrived in the `window` before `now`
  bool receivedWithin(std::size_t channel, TimeNs now, TimeNs window) const;
  /// whether a message for `channel` arrived since the last clearArrivals()
  bool arrived(std::size_t channel) const { return arrived_[channel] != 0; }
  /// whether `channel` sent more than one message between the last two clearArrivals(): a storm, whose
  /// messages say nothing about where a step begins
  bool repeated(std::size_t channel) const { return repeated_[channel] != 0; }
  /// forget which channels arrived (called at each tick)
  void clearArrivals();
  /// The clock went back to `now`: a receipt time after it would keep its channel fresh until the clock
  /// caught up. It becomes just older than stale_after: not fresh until the next message, still waited for.
  void clockWentBack(TimeNs now);
  ///@}

 private:
  TimeNs staleAfter_;
  std::vector<double> value_;
  std::vector<TimeNs> stamp_;           ///< receipt time of the last message (0 = never, as ros::Time::isZero)
  std::vector<std::uint8_t> absent_;    ///< 1 while the last JointState lacked the joint
  std::vector<std::uint32_t> arrived_;  ///< messages since clearArrivals()
  std::vector<std::uint8_t> repeated_;  ///< 1 if more than one arrived before the last clearArrivals()
};

}  // namespace corimp
