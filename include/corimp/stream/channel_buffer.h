#pragma once
// Each input channel's values in order of arrival, so every step a sender sends reaches a tick (even two that
// arrive together), and the value each tick took, so it can tell observed from dropped.

#include <cstdint>
#include <vector>

#include "corimp/stream/time_ns.h"

namespace corimp {

/// \brief Why a channel is (not) observed at a tick; logged once when it changes.
enum class ChannelState : std::uint8_t {
  Fresh,          ///< the tick took a finite value that arrived for it, or the last one is at most stale_after old
  NeverReceived,  ///< nothing has arrived yet
  Stale,          ///< the last value is older than stale_after
  NonFinite,      ///< the last value was NaN or inf
  Absent,         ///< the last JointState did not carry this joint (or had no effort for it)
};

/// "fresh", "never received", "stale", "NaN/inf", "absent from the message" (a JointState or group command)
const char* toString(ChannelState state);

/// \brief What ChannelBuffer::update made of a message.
enum class Arrival : std::uint8_t {
  Step,  ///< a value for a tick to come: queued
  /// the channel's newest value again, bit for bit (a constant command, or a storm's repeat): it refreshes the
  /// receipt time, and the channel counts as ready for the next tick, but nothing is queued
  Copy,
  /// a value for the tick just taken without it (it came after max_wait): the channel's value from now on,
  /// but not queued, or the channel would lag a step behind the others from then on
  Late,
};

/// \brief Per channel, a short FIFO of values not yet ticked and the receipt time of the last message, with
/// the staleness rule of the live repair node.
///
/// Per-joint Float64 commands carry no step. A step is one value per channel: a tick takes the oldest queued
/// value of each, so a sender catching up, whose two steps arrive together (roscpp hands over each topic's
/// queue in socket order, both values of one channel before the next channel's first), is ticked twice, not
/// merged into one. The rules that keep channels in step:
/// - a value bit-identical to the channel's newest one is a Copy;
/// - a channel that sent more than one message per tick it took (a storm: more arrivals than the ticks it was
///   queued for) keeps only its newest queued value, and is always ready: its newest value stands for each step,
///   and begins none (anyQueued() ignores it);
/// - a value arriving at most `lateWithin` after a tick that went out without it once max_wait was over, before
///   any channel's value for the next tick, is Late (and no arrival for the storm rule: it is the last tick's);
/// - a channel holding more values than any other, the oldest older than stale_after, lags (a value that came
///   later than that, queued for the step after its own): a tick drops that oldest value (lagDrops());
/// - a full queue drops its oldest value (overflows() counts them).
///
/// At a tick (take()), a channel that gave a queued value is Fresh, however long it waited: the node waited
/// for it, and a sender preempted between two joints spreads one step over more than stale_after. Otherwise it
/// is Fresh while its last message is at most stale_after old.
/// Every method is real-time safe: the vectors are sized once in the constructor.
class ChannelBuffer {
 public:
  /// `depth`: values queued per channel (the node's queue_size), at least 1; `lateWithin`: how long after a tick
  /// without it a channel's value is that tick's (the node's max_wait).
  ChannelBuffer(std::size_t channels, TimeNs staleAfter, std::size_t depth = 2, TimeNs lateWithin = 0);

  std::size_t size() const { return value_.size(); }

  /// \name Real-Time Safe Functions
  ///@{
  /// a message for `channel` arrived at `now` carrying `value` (NaN/inf allowed: it marks the channel missing)
  Arrival update(std::size_t channel, double value, TimeNs now);
  /// the last JointState arrived at `now` without this channel
  void markAbsent(std::size_t channel, TimeNs now);
  /// whether `channel` lets the next tick go: it has a queued value or a copy since the last tick, or it storms
  /// (its newest value stands for every step)
  bool ready(std::size_t channel) const {
    return queued_[channel] > 0 || copied_[channel] != 0 || storming_[channel] != 0;
  }
  /// whether `channel` has a value for the next tick: a queued one, or a copy since the last tick
  bool hasValue(std::size_t channel) const { return queued_[channel] > 0 || copied_[channel] != 0; }
  /// whether a channel that does not storm has a value queued (a step has begun; a storm's newest value stands
  /// for every step, and begins none)
  bool anyQueued() const;
  /// A tick at `now`: each channel takes its oldest queued value, and its state() and value() are set.
  /// `maxWaitOver`: the tick goes out because max_wait is over, without the channels that have not sent.
  void take(TimeNs now, bool maxWaitOver = false);
  /// the channel's state at the last take()
  ChannelState state(std::size_t channel) const { return state_[channel]; }
  /// the channel's value at the last take() (meaningful only when state() is Fresh)
  double value(std::size_t channel) const { return value_[channel]; }
  /// whether any message for `channel` arrived in the `window` before `now`
  bool receivedWithin(std::size_t channel, TimeNs now, TimeNs window) const;
  /// whether `channel` sent more messages before the last take() it sent to than the ticks it was queued for
  bool storming(std::size_t channel) const { return storming_[channel] != 0; }
  /// queued values `channel` lost to a full queue since the start
  std::uint64_t overflows(std::size_t channel) const { return overflows_[channel]; }
  /// queued values `channel` dropped since the start because it lagged the others
  std::uint64_t lagDrops(std::size_t channel) const { return lagDrops_[channel]; }
  /// The clock went back to `now`: a receipt time after it would keep its channel fresh until the clock
  /// caught up. It becomes just older than stale_after: not fresh until the next message, still waited for.
  void clockWentBack(TimeNs now);
  ///@}

 private:
  /// a queued value and its receipt time
  struct Queued {
    double value = 0.0;
    TimeNs at = 0;
  };
  /// the newest value `channel` holds: its newest queued one, else the one it took last
  double newest(std::size_t channel) const;
  /// the k-th oldest queued value of `channel`
  Queued& slot(std::size_t channel, std::size_t k) { return queue_[channel * depth_ + (head_[channel] + k) % depth_]; }
  const Queued& slot(std::size_t channel, std::size_t k) const {
    return queue_[channel * depth_ + (head_[channel] + k) % depth_];
  }
  void dropOldest(std::size_t channel);

  TimeNs staleAfter_;
  std::size_t depth_;
  TimeNs lateWithin_;
  TimeNs lastTake_ = 0;
  std::vector<double> value_;             ///< the value taken at the last take() (or a Late one since)
  std::vector<Queued> queue_;             ///< channel c's ring at [c * depth_, (c + 1) * depth_)
  std::vector<std::size_t> head_;         ///< index of the oldest queued value in the ring
  std::vector<std::size_t> queued_;       ///< values queued
  std::vector<TimeNs> stamp_;             ///< receipt time of the last message (0 = never, as ros::Time::isZero)
  std::vector<std::uint8_t> absent_;      ///< 1 while the last JointState lacked the joint
  std::vector<std::uint8_t> copied_;      ///< a Copy arrived since the last take()
  std::vector<std::uint32_t> arrived_;    ///< messages since the last take()
  std::vector<std::uint8_t> storming_;    ///< 1 if it sent more than it was queued for before the last take()
  std::vector<std::uint8_t> missed_;      ///< 1 if the last take() was after max_wait, and it gave it nothing
  std::vector<ChannelState> state_;       ///< at the last take()
  std::vector<std::uint64_t> overflows_;  ///< values dropped by a full queue
  std::vector<std::uint64_t> lagDrops_;   ///< values dropped because the channel lagged
  bool stepBegun_ = false;                ///< a value was queued since the last take()
};

}  // namespace corimp
