#include "corimp/missing/fault_schedule.h"

#include <algorithm>
#include <random>

#include "corimp/data/error.h"

namespace corimp {
namespace {

// rng() % span rather than std::uniform_int_distribution, whose draws the standard leaves to the library:
// the driver and the scorer must draw the same plan whatever they were built with.
std::int64_t uniform(std::mt19937_64& rng, std::int64_t low, std::int64_t high) {
  return low + static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(high - low + 1));
}

// `count` distinct channels of `channels`, as a 0/1 mask
std::vector<std::uint8_t> pickChannels(std::mt19937_64& rng, std::size_t channels, std::size_t count) {
  std::vector<std::size_t> order(channels);
  for (std::size_t j = 0; j < channels; ++j) order[j] = j;
  for (std::size_t j = channels; j > 1; --j)
    std::swap(order[j - 1], order[uniform(rng, 0, static_cast<std::int64_t>(j) - 1)]);
  std::vector<std::uint8_t> mask(channels, 0);
  for (std::size_t j = 0; j < count; ++j) mask[order[j]] = 1;
  return mask;
}

}  // namespace

const char* toString(FaultKind kind) {
  switch (kind) {
    case FaultKind::None:
      return "none";
    case FaultKind::DropOne:
      return "drop_one";
    case FaultKind::DropMany:
      return "drop_many";
    case FaultKind::NanBurst:
      return "nan_burst";
    case FaultKind::InfBurst:
      return "inf_burst";
    case FaultKind::PublisherRestart:
      return "publisher_restart";
    case FaultKind::StatePause:
      return "state_pause";
    case FaultKind::Storm:
      return "storm";
    case FaultKind::OutOfOrderStamps:
      return "out_of_order_stamps";
    case FaultKind::DuplicateStamps:
      return "duplicate_stamps";
    case FaultKind::ClockJump:
      return "clock_jump";
  }
  return "?";
}

const Choices<FaultKind>& schedulableFaultKinds() {
  static const Choices<FaultKind> kinds = [] {
    Choices<FaultKind> all;
    for (FaultKind kind : {FaultKind::DropOne, FaultKind::DropMany, FaultKind::NanBurst, FaultKind::InfBurst,
                           FaultKind::PublisherRestart, FaultKind::StatePause, FaultKind::Storm,
                           FaultKind::OutOfOrderStamps, FaultKind::DuplicateStamps})
      all.emplace_back(toString(kind), kind);
    return all;
  }();
  return kinds;
}

bool omitsFromGroupCommand(FaultKind kind) { return kind == FaultKind::DropMany; }

void FaultPlanConfig::validate() const {
  if (channels < 2) throw Error("fault plan: need at least 2 command channels, got " + std::to_string(channels));
  if (kinds.empty()) throw Error("fault plan: no fault kinds to draw from");
  for (FaultKind kind : kinds)
    if (kind == FaultKind::None || kind == FaultKind::ClockJump)
      throw Error(std::string("fault plan: '") + toString(kind) + "' cannot be scheduled");
  if (warmup < 0 || min_length < 1 || max_length < min_length || min_gap < 1 || max_gap < min_gap ||
      restart_min_down < 1 || restart_max_down < restart_min_down || restart_gap < 1 || out_of_order_lag < 1)
    throw Error("fault plan: lengths must be positive and each max at least its min");
  if (steps <= warmup) throw Error("fault plan: " + std::to_string(steps) + " steps leave no room after the warm-up");
}

FaultSchedule::FaultSchedule(const FaultPlanConfig& config) : config_(config) {
  config_.validate();
  std::mt19937_64 rng(config_.seed);
  const std::size_t n = config_.channels;
  std::int64_t step = config_.warmup;
  std::vector<FaultKind> round;  // every kind once, in a random order, then the next round
  while (true) {
    if (round.empty()) {
      round = config_.kinds;
      for (std::size_t k = round.size(); k > 1; --k)
        std::swap(round[k - 1], round[uniform(rng, 0, static_cast<std::int64_t>(k) - 1)]);
    }
    FaultEvent event;
    event.kind = round.back();
    round.pop_back();
    const bool restart = event.kind == FaultKind::PublisherRestart;
    const std::int64_t length = restart ? uniform(rng, config_.restart_min_down, config_.restart_max_down)
                                        : uniform(rng, config_.min_length, config_.max_length);
    const std::int64_t gap = uniform(rng, config_.min_gap, config_.max_gap) + (restart ? config_.restart_gap : 0);
    if (step + length + gap > config_.steps) break;
    event.begin = step;
    event.end = step + length;
    event.channels.assign(n, 0);
    event.infSign.assign(n, 1);
    switch (event.kind) {
      case FaultKind::DropOne:
        event.channels = pickChannels(rng, n, 1);
        break;
      case FaultKind::DropMany:
      case FaultKind::NanBurst:
      case FaultKind::InfBurst:
        // DropMany: 2..n (all of them sometimes); the bursts: 1..n
        event.channels =
            pickChannels(rng, n, uniform(rng, event.kind == FaultKind::DropMany ? 2 : 1, static_cast<std::int64_t>(n)));
        for (auto& sign : event.infSign) sign = uniform(rng, 0, 1) ? 1 : -1;
        break;
      case FaultKind::Storm:
        // a command channel, or joint_states (-1)
        event.stormChannel = static_cast<int>(uniform(rng, -1, static_cast<std::int64_t>(n) - 1));
        event.channels = pickChannels(rng, n, 1);
        if (event.stormChannel >= 0 && event.channels[event.stormChannel]) {
          event.channels[event.stormChannel] = 0;
          event.channels[(event.stormChannel + 1) % n] = 1;
        }
        break;
      case FaultKind::StatePause:
      case FaultKind::OutOfOrderStamps:
      case FaultKind::DuplicateStamps:
        event.channels = pickChannels(rng, n, 1);
        break;
      default:
        break;  // PublisherRestart: every channel goes with the process
    }
    events_.push_back(std::move(event));
    step += length + gap;
  }
  if (events_.empty()) throw Error("fault plan: " + std::to_string(config_.steps) + " steps hold no fault");
}

const FaultEvent* FaultSchedule::at(std::int64_t step) const {
  const auto after = std::upper_bound(events_.begin(), events_.end(), step,
                                      [](std::int64_t s, const FaultEvent& e) { return s < e.begin; });
  if (after == events_.begin()) return nullptr;
  const FaultEvent& event = *(after - 1);
  return step < event.end ? &event : nullptr;
}

}  // namespace corimp
