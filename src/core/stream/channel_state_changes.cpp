#include "corimp/stream/channel_state_changes.h"

namespace corimp {

ChannelStateChanges::ChannelStateChanges(std::vector<std::string> joints)
    : joints_(std::move(joints)), reported_(joints_.size(), ChannelState::NeverReceived) {}

bool ChannelStateChanges::changed(const ChannelBuffer& buffer) const {
  for (std::size_t j = 0; j < joints_.size(); ++j)
    if (buffer.state(j) != reported_[j]) return true;
  return false;
}

ChannelStateChanges::Report ChannelStateChanges::report(const ChannelBuffer& buffer) {
  Report report;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const ChannelState state = buffer.state(j);
    if (state == reported_[j]) continue;
    if (state == ChannelState::Fresh) {
      report.recovered.push_back(joints_[j]);
    } else if (state != ChannelState::NeverReceived) {
      report.missing.push_back(joints_[j] + " (" + toString(state) + ")");
    }
    reported_[j] = state;
  }
  return report;
}

}  // namespace corimp
