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
  add("ticks", static_cast<double>(ticks));
  add("fallback ticks", static_cast<double>(totals.fallbackRows));
  add("fallback ticks max_std", static_cast<double>(totals.highStdRows));
  add("fallback ticks no transition", static_cast<double>(totals.noTransitionRows));
  add("fallback ticks stale context", static_cast<double>(totals.staleContextRows));
  status.values.emplace_back("context mode", names.mode == ContextMode::Delayed ? "delayed" : "causal");
  add("latency mean s", totals.latencyCount ? totals.latencySum / totals.latencyCount : 0.0);
  add("latency max s", totals.latencyMax);
  add("ticks this period", static_cast<double>(events.ticks()));
  add("ticks without input", static_cast<double>(events.ticksWithoutInput()));
  add("clock jumps back", static_cast<double>(events.clockJumps()));
  if (names.groupCommands) {
    add("bad group commands", static_cast<double>(badGroupCommands));
    add("repeated group commands", static_cast<double>(assembler.repeatedGroupCommands()));
  }
  if (!names.contextTopic.empty()) {
    add("context age max s", events.contextAgeMax());
    add("context out of order", static_cast<double>(events.contextOutOfOrder()));
    add("context duplicate stamps", static_cast<double>(events.contextDuplicates()));
  }
  for (std::size_t j = 0; j < names.joints.size(); ++j) {
    add(names.joints[j] + " drop rate", ticks ? static_cast<double>(assembler.missingTicks(j)) / ticks : 0.0);
    add(names.joints[j] + " msgs per tick", events.messagesPerTick(j));
  }
  return status;
}

}  // namespace corimp
