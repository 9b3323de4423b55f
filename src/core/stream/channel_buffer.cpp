#include "corimp/stream/channel_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace corimp {
namespace {

/// bit for bit, so that a NaN repeated is a copy too
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

const char* toString(ChannelState state) {
  switch (state) {
    case ChannelState::Fresh:
      return "fresh";
    case ChannelState::NeverReceived:
      return "never received";
    case ChannelState::Stale:
      return "stale";
    case ChannelState::NonFinite:
      return "NaN/inf";
    case ChannelState::Absent:
      return "absent from the message";
  }
  return "?";
}

ChannelBuffer::ChannelBuffer(std::size_t channels, TimeNs staleAfter, std::size_t depth, TimeNs lateWithin)
    : staleAfter_(staleAfter),
      depth_(std::max<std::size_t>(depth, 1)),
      lateWithin_(lateWithin),
      value_(channels, 0.0),
      queue_(channels * depth_),
      head_(channels, 0),
      queued_(channels, 0),
      stamp_(channels, 0),
      absent_(channels, 0),
      copied_(channels, 0),
      arrived_(channels, 0),
      storming_(channels, 0),
      missed_(channels, 0),
      state_(channels, ChannelState::NeverReceived),
      overflows_(channels, 0),
      lagDrops_(channels, 0) {}

double ChannelBuffer::newest(std::size_t channel) const {
  return queued_[channel] > 0 ? slot(channel, queued_[channel] - 1).value : value_[channel];
}

void ChannelBuffer::dropOldest(std::size_t channel) {
  head_[channel] = (head_[channel] + 1) % depth_;
  --queued_[channel];
}

Arrival ChannelBuffer::update(std::size_t channel, double value, TimeNs now) {
  const bool first = stamp_[channel] == 0;
  stamp_[channel] = now;
  absent_[channel] = 0;
  if (missed_[channel] && queued_[channel] == 0 && !stepBegun_ && !first && now - lastTake_ <= lateWithin_) {
    value_[channel] = value;
    return Arrival::Late;  // the last take's message: no arrival since it (or a late channel would storm)
  }
  ++arrived_[channel];
  if (!first && sameBits(value, newest(channel))) {
    copied_[channel] = 1;
    return Arrival::Copy;
  }
  stepBegun_ = stepBegun_ || !storming_[channel];  // a storm's messages begin no step
  if (storming_[channel] && queued_[channel] > 0) {
    slot(channel, queued_[channel] - 1) = {value, now};  // a storm's values stand for one step: the newest counts
    return Arrival::Step;
  }
  if (queued_[channel] == depth_) {
    dropOldest(channel);
    ++overflows_[channel];
  }
  slot(channel, queued_[channel]++) = {value, now};
  return Arrival::Step;
}

void ChannelBuffer::markAbsent(std::size_t channel, TimeNs now) {
  stamp_[channel] = now;
  absent_[channel] = 1;
  ++arrived_[channel];
}

bool ChannelBuffer::anyQueued() const {
  for (std::size_t c = 0; c < queued_.size(); ++c)
    if (queued_[c] > 0 && !storming_[c]) return true;
  return false;
}

void ChannelBuffer::take(TimeNs now, bool maxWaitOver) {
  const std::size_t n = value_.size();
  std::size_t most = 0, second = 0;  // the longest two queues
  for (std::size_t c = 0; c < n; ++c) {
    second = std::max(second, std::min(most, queued_[c]));
    most = std::max(most, queued_[c]);
  }
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t others = queued_[c] == most ? second : most;
    if (queued_[c] >= 2 && queued_[c] > others && now - slot(c, 0).at > staleAfter_) {
      dropOldest(c);  // it lags: that value's step has gone out
      ++lagDrops_[c];
    }
    const bool took = queued_[c] > 0;
    if (took) {
      value_[c] = slot(c, 0).value;
      dropOldest(c);
    }
    ChannelState& state = state_[c];
    if (stamp_[c] == 0) {
      state = ChannelState::NeverReceived;
    } else if (absent_[c]) {
      state = ChannelState::Absent;
    } else if (!std::isfinite(value_[c])) {
      state = ChannelState::NonFinite;
    } else if (took || copied_[c] || now - stamp_[c] <= staleAfter_) {
      state = ChannelState::Fresh;
    } else {
      state = ChannelState::Stale;
    }
    // Merged steps arrive twice per take but stay queued for the next one; a storm's messages do not. A take
    // without any message from it (its storm came after the other channels' step) says nothing.
    if (arrived_[c] > 0) storming_[c] = arrived_[c] > 1 + queued_[c];
    missed_[c] = maxWaitOver && !took && !copied_[c];
    arrived_[c] = 0;
    copied_[c] = 0;
  }
  stepBegun_ = anyQueued();
  lastTake_ = now;
}

bool ChannelBuffer::receivedWithin(std::size_t channel, TimeNs now, TimeNs window) const {
  return stamp_[channel] != 0 && now - stamp_[channel] <= window;
}

void ChannelBuffer::clockWentBack(TimeNs now) {
  for (TimeNs& stamp : stamp_)
    if (stamp > now) stamp = std::max<TimeNs>(1, now - staleAfter_ - 1);  // 0 would read "never received"
  for (Queued& queued : queue_) queued.at = std::min(queued.at, now);
  lastTake_ = std::min(lastTake_, now - lateWithin_ - 1);
}

}  // namespace corimp
