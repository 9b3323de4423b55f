#pragma once
// What imputer_node did during a live fault campaign, fault by fault: outputs lost, NaN/inf published,
// latency, repaired RMSE against zero-fill, whether it recovered and what its /diagnostics said.

#include <time.h>

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/data/matrix.h"
#include "corimp/missing/fault_schedule.h"
#include "corimp/stream/converter_config.h"

namespace corimp {

/// steady (CLOCK_MONOTONIC) nanoseconds: one clock for every process of a campaign, whatever ROS time does
inline std::int64_t steadyNanoseconds() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
}

/// \brief One RepairedEffort as the scorer received it.
struct CampaignOutput {
  std::int64_t receivedNs = 0;     ///< steady clock (CLOCK_MONOTONIC, shared by every process here)
  std::uint32_t seq = 0;           ///< header.seq: roscpp numbers each publisher's messages
  std::vector<std::int64_t> tags;  ///< per channel: the step tag of an observed value, -1 where not observed
  std::vector<double> effort;
};

/// \brief One control step as the driver sent it (only values sent to a connected subscriber count).
struct CampaignSentStep {
  std::int64_t step = 0;
  std::int64_t sentNs = 0;   ///< steady clock, after the step's last command
  std::uint32_t finite = 0;  ///< finite command values sent
};

/// \brief One /diagnostics status of the node under test.
struct CampaignStatus {
  std::int64_t receivedNs = 0;
  int level = 0;  ///< diagnostic_msgs::DiagnosticStatus level
  std::string message;
  /// group command input: the status's values "repeated group commands" (copies of the last array, since the
  /// node started) and "bad group commands" (arrays it could not read); -1 where the status has none
  std::int64_t repeatedGroupCommands = -1;
  std::int64_t badGroupCommands = -1;
};

/// \brief What the campaign ran and what came back.
struct CampaignRecord {
  const FaultSchedule* schedule = nullptr;
  const MatrixF* truth = nullptr;  ///< the driver's efforts: step s sends row s mod rows
  std::int64_t startNs = 0;        ///< steady time of step 0
  double rate = 0.0;               ///< steps per second
  /// how the driver sent the commands: Float64Topics or Float64MultiArray (one group command per step)
  ActionSource input = ActionSource::Float64Topics;
  std::vector<CampaignOutput> outputs;  ///< in order of receipt
  std::vector<CampaignSentStep> sent;
  std::vector<CampaignStatus> statuses;    ///< in order of receipt
  std::vector<std::int64_t> clockJumpsNs;  ///< steady times /clock was seen going backwards
};

/// \brief How the report cuts the record into fault windows and judges recovery. Lengths in steps.
struct CampaignReportSettings {
  std::int64_t tail = 100;  ///< a fault's window runs on this long after it ends (its aftermath)
  std::int64_t clock_jump_window =
      300;                          ///< steps after a clock jump that form its window (one the end cuts is not scored)
  std::int64_t recovered_run = 20;  ///< recovery: this many sent steps in a row answered with every channel observed
  double recovery_deadline = 3.0;   ///< seconds after a fault's end (or a clock jump) by which it must recover
};

/// \brief The numbers of one fault kind (or of the steps between faults: kind None).
struct FaultRow {
  FaultKind kind = FaultKind::None;
  std::uint64_t injected = 0;  ///< events (clock jumps observed) the driver sent at least one step of
  /// events the driver, stalled, sent no step of: never injected, so not scored (a restart sends none by design)
  std::uint64_t unsent = 0;
  std::uint64_t sentSteps = 0;  ///< steps in its windows with a finite value sent to the node
  std::uint64_t lostSteps = 0;  ///< of those, steps whose values no output carried (but merged and stalled ones)
  /// steps no output carried that the driver, running late, sent less than a quarter period before the next:
  /// per-joint Float64 commands carry no step, so two steps that close together are one to the node. None on
  /// group command input: there each array is its whole step, and two close together are still two.
  std::uint64_t mergedSteps = 0;
  /// steps no output carried that came while the node published nothing for more than two periods (it was not
  /// scheduled, or fell behind): its queues of two per topic then keep only the newest steps
  std::uint64_t stalledSteps = 0;
  std::uint64_t lostInTransport = 0;  ///< outputs published but never received (header.seq gaps)
  std::uint64_t outputs = 0;
  std::uint64_t silentOutputs = 0;      ///< outputs without any observed channel (the watchdog's ticks)
  std::uint64_t repeats = 0;            ///< outputs whose newest step an earlier output already answered
  std::uint64_t mixed = 0;              ///< outputs whose observed values came from different steps
  std::uint64_t falseDrops = 0;         ///< channels sent finite in an output's step but repaired as missing in it
  std::uint64_t nonFinite = 0;          ///< NaN or inf values published
  std::uint64_t passThroughErrors = 0;  ///< observed values that are not bit for bit what was sent
  std::vector<double> latencyUs;        ///< per answered step: its last command sent -> its first output received
  double maxGapMs = 0.0;                ///< longest time between two outputs received
  std::uint64_t imputedEntries = 0;
  double sseRepaired = 0.0;      ///< Σ (output - truth)² over the entries not observed at their tick
  double sseZero = 0.0;          ///< Σ truth² over them: what zero-fill scores
  double sseHold = 0.0;          ///< Σ (last observed value - truth)²: what holding the last command scores
  std::uint64_t recovered = 0;   ///< events after which the node recovered (recovered_run, and an OK status)
  double worstRecoveryMs = 0.0;  ///< longest fault end -> recovered
  std::uint64_t explained = 0;   ///< events whose window holds a status naming the fault (diagnosticsWord)
  std::string example;           ///< the first WARN status message seen in one of its windows

  double percentileUs(double q) const;
  double rmseRepaired() const;
  double rmseZero() const;
  double rmseHold() const;
};

/// the key of the status value that counts copies of the last group command
inline constexpr char kRepeatedGroupCommands[] = "repeated group commands";

/// the phrase imputer_node's /diagnostics message uses for `event` (a clock jump: event == nullptr) on `input`;
/// for a storm of group commands, which the message does not name, kRepeatedGroupCommands: a status names that
/// storm if its value has grown since the status before
const char* diagnosticsWord(const FaultEvent* event, ActionSource input = ActionSource::Float64Topics);

/// One row per fault kind in the record (None first, then the schedule's kinds, then ClockJump if any).
std::vector<FaultRow> reportFaultCampaign(const CampaignRecord& record, const CampaignReportSettings& settings = {});

/// the rows as a Markdown table
std::string faultTableMarkdown(const std::vector<FaultRow>& rows);
/// the rows as JSON text (every field, percentiles instead of the samples)
std::string faultTableJson(const std::vector<FaultRow>& rows);

}  // namespace corimp
