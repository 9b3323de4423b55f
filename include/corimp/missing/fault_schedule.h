#pragma once
// The live fault campaign's plan: which fault hits which input of imputer_node over which control steps.
// Drawn from a seed, so the driver that injects it and the scorer that attributes the outputs make the
// same plan without talking to each other.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/data/text.h"

namespace corimp {

/// \brief One kind of fault the campaign injects (or, for ClockJump, observes).
enum class FaultKind : std::uint8_t {
  None,              ///< between faults: the clean baseline
  DropOne,           ///< one command channel is not sent
  DropMany,          ///< two or more command channels (sometimes all) are not sent
  NanBurst,          ///< one or more channels carry NaN
  InfBurst,          ///< one or more channels carry +inf or -inf
  PublisherRestart,  ///< the process publishing commands and joint_states is killed (SIGKILL), then restarted
  StatePause,        ///< joint_states stops, then resumes
  Storm,             ///< one topic gets storm_factor messages per step
  OutOfOrderStamps,  ///< joint_states also re-sends an older state with its older stamp, after the current one
  DuplicateStamps,   ///< joint_states sent twice per step with one stamp, and every other step keeps the last stamp
  ClockJump,         ///< sim time jumped backwards (rosbag play --loop --clock); observed, never scheduled
};

/// "none", "drop_one", "drop_many", "nan_burst", "inf_burst", "publisher_restart", "state_pause", "storm",
/// "out_of_order_stamps", "duplicate_stamps", "clock_jump"
const char* toString(FaultKind kind);
/// every kind a schedule can hold, by name (not None or ClockJump)
const Choices<FaultKind>& schedulableFaultKinds();

/// \brief One fault over the control steps [begin, end).
struct FaultEvent {
  FaultKind kind = FaultKind::None;
  std::int64_t begin = 0;
  std::int64_t end = 0;
  /// per command channel: 1 where this fault drops it (DropOne, DropMany), or sends NaN / inf (the bursts).
  /// The faults that leave every command channel intact (restart excepted) drop one "witness" channel, so
  /// the repair depends on what the fault hits (the context, the step timing) and its RMSE means something.
  std::vector<std::uint8_t> channels;
  /// InfBurst: per channel, +1 or -1
  std::vector<std::int8_t> infSign;
  /// Storm: the storming command channel, or -1 for joint_states
  int stormChannel = -1;

  bool hits(std::size_t channel) const { return channel < channels.size() && channels[channel] != 0; }
};

/// On a group command input (one Float64MultiArray a step) a dropped channel has no message of its own to leave out:
/// whether `kind` leaves out the entries of the channels it drops (a labelled layout without them, the form
/// channel_dropper_node writes) rather than sending them as NaN. DropMany does; DropOne and the witness channel of
/// the other faults send NaN, so that one campaign sees both forms.
bool omitsFromGroupCommand(FaultKind kind);

/// \brief How a schedule is drawn. Lengths in control steps.
struct FaultPlanConfig {
  std::uint64_t seed = 0;
  std::int64_t steps = 0;        ///< campaign length; no event starts after steps - the longest gap
  std::size_t channels = 0;      ///< command channels
  std::vector<FaultKind> kinds;  ///< in rounds: each kind once per round, in a random order
  std::int64_t warmup = 1000;    ///< clean steps before the first fault
  std::int64_t min_length = 20;  ///< fault length, uniform in [min_length, max_length]
  std::int64_t max_length = 200;
  std::int64_t min_gap = 300;  ///< clean steps after a fault, uniform in [min_gap, max_gap]
  std::int64_t max_gap = 600;
  std::int64_t restart_min_down = 200;  ///< PublisherRestart: time the process stays dead
  std::int64_t restart_max_down = 500;
  std::int64_t restart_gap = 2500;     ///< clean steps after a restart: a new process takes a while to connect
  std::int64_t out_of_order_lag = 20;  ///< OutOfOrderStamps: how many steps old the re-sent state is

  /// Throws Error naming the bad field.
  void validate() const;
};

/// \brief The faults of one campaign, in step order, none overlapping.
class FaultSchedule {
 public:
  explicit FaultSchedule(const FaultPlanConfig& config);

  const FaultPlanConfig& config() const { return config_; }
  const std::vector<FaultEvent>& events() const { return events_; }
  /// the event active at `step`, or nullptr between faults
  const FaultEvent* at(std::int64_t step) const;

 private:
  FaultPlanConfig config_;
  std::vector<FaultEvent> events_;
};

}  // namespace corimp
