#include "corimp/stream/repair_events.h"

#include <algorithm>
#include <cstdio>

#include "corimp/stream/live_repair.h"

namespace corimp {
namespace {

// a channel or topic sending more than this many messages per tick is storming (the node's queues drop
// some of a storm's messages before it counts them)
constexpr double kStormMessagesPerTick = 2.0;

std::string seconds(TimeNs ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g s", static_cast<double>(ns) * 1e-9);
  return text;
}

}  // namespace

StampOrder stampOrder(TimeNs stamp, TimeNs newest) {
  if (stamp == 0 || newest == 0 || stamp > newest) return StampOrder::InOrder;
  if (stamp == newest) return StampOrder::Duplicate;
  return newest - stamp > kStampJump ? StampOrder::ClockJump : StampOrder::OutOfOrder;
}

RepairEvents::RepairEvents(std::size_t channels)
    : missing_(channels, 0), missingWhy_(channels, ChannelState::Fresh), messages_(channels, 0) {}

void RepairEvents::contextMessage(StampOrder order) {
  ++contextMessages_;
  contextOutOfOrder_ += order == StampOrder::OutOfOrder;
  contextDuplicates_ += order == StampOrder::Duplicate;
}

void RepairEvents::tick(const std::vector<ChannelState>& state, bool withoutInput, TimeNs contextAge) {
  ++ticks_;
  ticksWithoutInput_ += withoutInput;
  for (std::size_t j = 0; j < missing_.size(); ++j) {
    if (state[j] == ChannelState::Fresh) continue;
    ++missing_[j];
    missingWhy_[j] = state[j];
  }
  if (contextAge < 0) {
    ++contextMissingTicks_;
  } else {
    contextAgeMax_ = std::max(contextAgeMax_, contextAge);
  }
}

void RepairEvents::repaired(std::uint8_t fallbackCauses) {
  fallbackTicks_ += fallbackCauses != 0;
  fallbackCauses_ |= fallbackCauses;
}

void RepairEvents::clockJumpedBack(TimeNs by) {
  ++clockJumps_;
  clockJumpBy_ = std::max(clockJumpBy_, by);
}

void RepairEvents::reset() {
  std::fill(missing_.begin(), missing_.end(), 0);
  std::fill(messages_.begin(), messages_.end(), 0);
  ticks_ = ticksWithoutInput_ = fallbackTicks_ = 0;
  fallbackCauses_ = 0;
  contextMessages_ = contextOutOfOrder_ = contextDuplicates_ = contextMissingTicks_ = clockJumps_ = 0;
  clockJumpBy_ = 0;
  contextAgeMax_ = -1;
}

double RepairEvents::messagesPerTick(std::size_t channel) const {
  return ticks_ ? static_cast<double>(messages_[channel]) / static_cast<double>(ticks_) : 0.0;
}

std::string RepairEvents::describe(const std::vector<std::string>& joints, const std::string& contextTopic,
                                   TimeNs staleContext, bool& warn) const {
  std::vector<std::string> items;
  const std::string perTicks = " of " + std::to_string(ticks_) + " ticks";
  if (clockJumps_)
    items.push_back("clock jumped back " + seconds(clockJumpBy_) +
                    (clockJumps_ > 1 ? " (" + std::to_string(clockJumps_) + " times)" : std::string()) +
                    ", receipt times reset");
  // missing channels, grouped by why
  for (ChannelState why :
       {ChannelState::Stale, ChannelState::NonFinite, ChannelState::Absent, ChannelState::NeverReceived}) {
    std::string channels;
    for (std::size_t j = 0; j < missing_.size(); ++j) {
      if (!missing_[j] || missingWhy_[j] != why) continue;
      channels += (channels.empty() ? "" : ", ") + joints[j] + " (" + std::to_string(missing_[j]) + perTicks + ")";
    }
    if (!channels.empty()) items.push_back(std::string(toString(why)) + ": " + channels);
  }
  if (ticksWithoutInput_) items.push_back(std::to_string(ticksWithoutInput_) + perTicks + " without input");
  for (std::size_t j = 0; j < messages_.size(); ++j) {
    if (ticks_ && messagesPerTick(j) > kStormMessagesPerTick) {
      char text[160];
      std::snprintf(text, sizeof text, "storm: %s %.1f msgs/tick", joints[j].c_str(), messagesPerTick(j));
      items.push_back(text);
    }
  }
  if (!contextTopic.empty()) {
    const double contextPerTick = ticks_ ? static_cast<double>(contextMessages_) / static_cast<double>(ticks_) : 0.0;
    if (contextPerTick > kStormMessagesPerTick) {
      char text[160];
      std::snprintf(text, sizeof text, "storm: %s %.1f msgs/tick", contextTopic.c_str(), contextPerTick);
      items.push_back(text);
    }
    if (contextMissingTicks_)
      items.push_back("context never received (" + std::to_string(contextMissingTicks_) + perTicks + ")");
    if (contextAgeMax_ > staleContext) items.push_back("context stale " + seconds(contextAgeMax_) + " at worst");
    if (contextOutOfOrder_) items.push_back("context out of order: " + std::to_string(contextOutOfOrder_) + " ignored");
  }
  if (fallbackTicks_)
    items.push_back("fallback: " + fallbackCauseText(fallbackCauses_) + " (" + std::to_string(fallbackTicks_) +
                    perTicks + ")");
  warn = !items.empty();
  if (contextDuplicates_) items.push_back("context duplicate stamps: " + std::to_string(contextDuplicates_));
  if (!warn) items.insert(items.begin(), "all channels observed");
  std::string line;
  for (const std::string& item : items) line += (line.empty() ? "" : "; ") + item;
  return line;
}

}  // namespace corimp
