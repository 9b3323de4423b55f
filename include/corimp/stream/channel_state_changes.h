#pragma once
// Which effort channels went missing or came back since the node last said so: what its "missing, now repaired"
// and "observed again" lines name, at most one pair a diagnostics period.

#include <string>
#include <vector>

#include "corimp/stream/channel_buffer.h"

namespace corimp {

/// \brief The channels' states last reported, and the changes since.
class ChannelStateChanges {
 public:
  explicit ChannelStateChanges(std::vector<std::string> joints);

  /// \name Real-Time Safe Functions
  ///@{
  /// whether some channel of `buffer` is in another state than last reported
  bool changed(const ChannelBuffer& buffer) const;
  ///@}

  struct Report {
    std::vector<std::string> missing;    ///< "joint (state)" of each channel no longer fresh
    std::vector<std::string> recovered;  ///< each channel fresh again
  };
  /// The changes since the last report, which it makes the states reported. A channel that has never received
  /// anything is in neither list (the node says so once, on its own). Allocates: only state changes pay for it.
  Report report(const ChannelBuffer& buffer);

 private:
  std::vector<std::string> joints_;
  std::vector<ChannelState> reported_;
};

}  // namespace corimp
