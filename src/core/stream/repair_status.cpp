#include "corimp/stream/repair_status.h"

#include <algorithm>
#include <sstream>

namespace corimp {

void RepairTotals::published(std::uint8_t causes, double latency) {
  fallbackRows += causes ? 1 : 0;
  highStdRows += causes & kHighStd ? 1 : 0;
  noTransitionRows += causes & kNoTransition ? 1 : 0;
  staleContextRows += causes & kStaleContext ? 1 : 0;
  latencySum += latency;
  latencyMax = std::max(latencyMax, latency);
  ++latencyCount;
}

void RepairTotals::startPeriod() {
  latencySum = latencyMax = 0.0;
  latencyCount = 0;
}

RepairStatus repairStatus(const StepAssembler& assembler, const RepairTotals& totals, const RepairStatusNames& names,
                          std::uint64_t badGroupCommands) {
  RepairStatus status;
  const RepairEvents& events = assembler.events();
  const std::uint64_t ticks = assembler.ticks();
  // What happened since the last status, so a fault shorter than the period is still seen.
  bool warn = false;
  const std::string period = events.describe(names.joints, names.contextTopic, names.staleContext, warn);
  const bool stalled = ticks > 0 && events.ticks() == 0;
  status.warn = ticks == 0 || stalled || warn;
  status.message = ticks == 0 ? "no tick yet" : stalled ? "no tick this period" : period;
  const auto add = [&status](const std::string& key, double value) {
    std::ostringstream text;
    text << value;
    status.values.emplace_back(key, text.str());
  };
  // counters in full: six significant digits would stop a 1 kHz node's tick count moving after 17 minutes
  const auto count = [&status](const std::string& key, std::uint64_t value) {
    status.values.emplace_back(key, std::to_string(value));
  };
  count("ticks", ticks);
  count("fallback ticks", totals.fallbackRows);
  count("fallback ticks max_std", totals.highStdRows);
  count("fallback ticks no transition", totals.noTransitionRows);
  count("fallback ticks stale context", totals.staleContextRows);
  status.values.emplace_back("context mode", toString(names.mode));
  add("latency mean s", totals.latencyCount ? totals.latencySum / totals.latencyCount : 0.0);
  add("latency max s", totals.latencyMax);
  count("ticks this period", events.ticks());
  count("ticks without input", events.ticksWithoutInput());
  count("clock jumps back", events.clockJumps());
  if (names.groupCommands) {
    count("bad group commands", badGroupCommands);
    count("repeated group commands", assembler.repeatedGroupCommands());
  }
  if (!names.contextTopic.empty()) {
    add("context age max s", events.contextAgeMax());
    count("context out of order", events.contextOutOfOrder());
    count("context duplicate stamps", events.contextDuplicates());
  }
  for (std::size_t j = 0; j < names.joints.size(); ++j) {
    add(names.joints[j] + " drop rate", ticks ? static_cast<double>(assembler.missingTicks(j)) / ticks : 0.0);
    add(names.joints[j] + " msgs per tick", events.messagesPerTick(j));
  }
  return status;
}

}  // namespace corimp
