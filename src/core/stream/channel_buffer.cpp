#include "corimp/stream/channel_buffer.h"

#include <algorithm>
#include <cmath>

namespace corimp {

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
      return "absent from JointState";
  }
  return "?";
}

ChannelBuffer::ChannelBuffer(std::size_t channels, TimeNs staleAfter)
    : staleAfter_(staleAfter),
      value_(channels, 0.0),
      stamp_(channels, 0),
      absent_(channels, 0),
      arrived_(channels, 0),
      repeated_(channels, 0) {}

void ChannelBuffer::update(std::size_t channel, double value, TimeNs now) {
  value_[channel] = value;
  stamp_[channel] = now;
  absent_[channel] = 0;
  ++arrived_[channel];
}

void ChannelBuffer::markAbsent(std::size_t channel, TimeNs now) {
  stamp_[channel] = now;
  absent_[channel] = 1;
  ++arrived_[channel];
}

ChannelState ChannelBuffer::state(std::size_t channel, TimeNs now) const {
  if (stamp_[channel] == 0) return ChannelState::NeverReceived;
  if (absent_[channel]) return ChannelState::Absent;
  if (!std::isfinite(value_[channel])) return ChannelState::NonFinite;
  if (!arrived_[channel] && now - stamp_[channel] > staleAfter_) return ChannelState::Stale;
  return ChannelState::Fresh;
}

bool ChannelBuffer::receivedWithin(std::size_t channel, TimeNs now, TimeNs window) const {
  return stamp_[channel] != 0 && now - stamp_[channel] <= window;
}

void ChannelBuffer::clearArrivals() {
  for (std::size_t j = 0; j < arrived_.size(); ++j) {
    repeated_[j] = arrived_[j] > 1;
    arrived_[j] = 0;
  }
}

void ChannelBuffer::clockWentBack(TimeNs now) {
  for (TimeNs& stamp : stamp_)
    if (stamp > now) stamp = std::max<TimeNs>(1, now - staleAfter_ - 1);  // 0 would read "never received"
}

}  // namespace corimp
