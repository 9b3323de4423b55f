#pragma once
// What the live repair node's /diagnostics status says, without ROS: the rows published since the start (by
// fallback cause) and this period's latency, next to StepAssembler's counters, as a level, a message and the
// status's key/value pairs.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "corimp/stream/state_context_repair.h"
#include "corimp/stream/step_assembler.h"

namespace corimp {

/// \brief The published rows: their fallbacks since the start, their latency since the last status.
class RepairTotals {
 public:
  /// \name Real-Time Safe Functions
  ///@{
  /// a row went out with these FallbackCause bits, `latency` seconds after the input it answers arrived
  void published(std::uint8_t causes, double latency);
  ///@}
  /// the next status's latency starts from here
  void startPeriod();

  std::uint64_t fallbackRows = 0;      ///< rows with a fallback, of any cause
  std::uint64_t highStdRows = 0;       ///< ... for a standard deviation above max_std
  std::uint64_t noTransitionRows = 0;  ///< ... for want of (s_t, s_{t+1}) in delayed mode
  std::uint64_t staleContextRows = 0;  ///< ... for a state older than max_context_age in causal mode
  double latencySum = 0.0;             ///< seconds, this period
  double latencyMax = 0.0;
  std::uint64_t latencyCount = 0;
};

/// \brief What the status names besides the counters: the node's params.
struct RepairStatusNames {
  std::vector<std::string> joints;
  std::string contextTopic;  ///< empty: no context
  ContextMode mode = ContextMode::Causal;
  bool groupCommands = false;  ///< input_type float64_multi_array: the group command counters are shown
  TimeNs staleContext = 0;     ///< a context older than this at a tick is stale (wait_window)
};

/// \brief One /diagnostics status.
struct RepairStatus {
  bool warn = false;  ///< WARN, else OK
  std::string message;
  std::vector<std::pair<std::string, std::string>> values;
};

/// The status of the period since the last one: WARN before the first tick, in a period without one, or when
/// something happened (RepairEvents::describe); `badGroupCommands`: the group commands dropped as malformed.
RepairStatus repairStatus(const StepAssembler& assembler, const RepairTotals& totals, const RepairStatusNames& names,
                          std::uint64_t badGroupCommands);

}  // namespace corimp
