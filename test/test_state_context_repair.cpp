// The live repair's context modes without ROS. causal: a row is repaired at its tick with the latest
// state. delayed: a row waits for the next state and is repaired with (s_t, s_{t+1}) when it arrives,
// late ticks of one step wait with it, a state just behind its efforts is still their s_t, and a row
// without a transition (s_t or s_{t+1} lost or too late) is handed on with its missing channels held. The
// model echoes its context into the missing
// channels, so each repaired value says which states the row was paired with. No tick allocates.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.h"
#include "corimp/data/error.h"
#include "corimp/stream/state_context_repair.h"
#include "live_repair_fixtures.h"

namespace corimp {
namespace {

const TimeNs kMs = 1000000;

/// One StateContextRepair over 4 channels and a 2-column state, recording what it hands on.
struct Recorder {
  struct Output {
    TimeNs tick;
    std::vector<double> effort;
    std::vector<std::uint8_t> held;
    std::uint8_t causes;
  };

  explicit Recorder(ContextMode mode, StaleContextFallback staleFallback = StaleContextFallback::Model) {
    StateContextRepair::Timing timing;
    timing.maxStateAge = 30 * kMs;
    timing.staleFallback = staleFallback;
    timing.stateFreshFor = 20 * kMs;
    timing.lateStateWithin = 5 * kMs;
    timing.maxRowWait = 75 * kMs;
    repair = std::make_unique<StateContextRepair>(std::make_unique<test::ContextEchoImputer>(), 4, 2, mode, StdGate{},
                                                  timing, [this](TimeNs tick) {
                                                    const LiveRepair& r = repair->repair();
                                                    outputs.push_back({tick, r.effort(), r.held(), r.fallbackCauses()});
                                                  });
  }
  void state(float position, float velocity, TimeNs now) {
    repair->state() << position, velocity;
    repair->onState(now);
  }

  std::unique_ptr<StateContextRepair> repair;
  std::vector<Output> outputs;
};

const std::vector<std::uint8_t> kLastTwoMissing = {1, 1, 0, 0};

TEST(StateContextRepair, CausalRepairsAtTheTickWithTheLatestState) {
  Recorder r(ContextMode::Causal);
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 5 * kMs);  // before any state: zeros
  r.state(0.3f, -0.4f, 10 * kMs);
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 12 * kMs);
  ASSERT_EQ(r.outputs.size(), 2u);
  // context s_t: missing channels 2, 3 are past the 2 context columns: the echo's 0.5
  EXPECT_EQ(r.outputs[1].tick, 12 * kMs);
  EXPECT_EQ(r.outputs[1].effort, (std::vector<double>{0.1, 0.2, 0.5, 0.5}));
  r.repair->onTick({0.1, 0.0, 0.0, 0.0}, {1, 0, 1, 1}, 13 * kMs);
  EXPECT_EQ(r.outputs[2].effort[1], -0.4f) << "channel 1 echoes s_t's velocity";
  EXPECT_EQ(r.repair->waiting(), 0u);
}

TEST(StateContextRepair, CausalRowsWhoseStateIsTooOldGetTheStaleContextFallback) {
  for (const auto fallback : {StaleContextFallback::Zero, StaleContextFallback::Hold, StaleContextFallback::Model}) {
    Recorder r(ContextMode::Causal, fallback);
    r.repair->onTick({0.1, 0.2, 0.7, 0.8}, {1, 1, 1, 1}, 5 * kMs);  // every channel observed: the values to hold
    r.state(0.3f, -0.4f, 10 * kMs);
    r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 40 * kMs);  // 30 ms old: still repaired from it
    r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 41 * kMs);  // 31 ms: too old
    ASSERT_EQ(r.outputs.size(), 3u);
    EXPECT_EQ(r.outputs[1].effort, (std::vector<double>{0.1, 0.2, 0.5, 0.5}));
    EXPECT_EQ(r.outputs[1].causes, 0);
    const std::vector<double> expected = fallback == StaleContextFallback::Zero ? std::vector<double>{0.1, 0.2, 0, 0}
                                         : fallback == StaleContextFallback::Hold
                                             ? std::vector<double>{0.1, 0.2, 0.7, 0.8}
                                             : r.outputs[1].effort;
    EXPECT_EQ(r.outputs[2].effort, expected);
    EXPECT_EQ(r.outputs[2].causes, fallback == StaleContextFallback::Model ? 0 : kStaleContext);
    // a new state: repaired from it again
    r.state(0.3f, -0.4f, 42 * kMs);
    r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 43 * kMs);
    EXPECT_EQ(r.outputs[3].causes, 0);
  }
}

TEST(StateContextRepair, DelayedPairsTheRowWithTheNextStateAndKeepsItsTickTime) {
  Recorder r(ContextMode::Delayed);
  r.state(0.3f, -0.4f, 10 * kMs);                                     // s_t
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 12 * kMs);  // a_t, channels 2, 3 dropped
  EXPECT_TRUE(r.outputs.empty()) << "published before s_{t+1}";
  EXPECT_EQ(r.repair->waiting(), 1u);
  r.state(0.6f, 0.8f, 60 * kMs);  // s_{t+1}
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_EQ(r.outputs[0].tick, 12 * kMs);
  // context (s_t, s_{t+1}) = (0.3, -0.4, 0.6, 0.8): channels 2, 3 echo s_{t+1}
  EXPECT_EQ(r.outputs[0].effort, (std::vector<double>{0.1, 0.2, 0.6f, 0.8f}));
  EXPECT_EQ(r.outputs[0].causes, 0);
  // and s_{t+1} is the next row's s_t
  r.repair->onTick({0.0, 0.0, 0.0, 0.0}, {0, 0, 1, 1}, 62 * kMs);
  r.state(0.9f, 1.0f, 110 * kMs);
  ASSERT_EQ(r.outputs.size(), 2u);
  EXPECT_EQ(r.outputs[1].effort, (std::vector<double>{0.6f, 0.8f, 0.0, 0.0}));
}

TEST(StateContextRepair, RowsCarryTheStampTheirTickWasGiven) {
  // an input's own stamp (a JointState's header, the sender's clock) goes out with its row; timing stays on `now`
  Recorder causal(ContextMode::Causal);
  causal.state(0.3f, -0.4f, 10 * kMs);
  causal.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 12 * kMs, 3 * kMs);
  ASSERT_EQ(causal.outputs.size(), 1u);
  EXPECT_EQ(causal.outputs[0].tick, 3 * kMs);
  Recorder delayed(ContextMode::Delayed);
  delayed.state(0.3f, -0.4f, 10 * kMs);
  delayed.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 12 * kMs, 4 * kMs);
  delayed.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 46 * kMs, 5 * kMs);  // its s_t is 36 ms old
  delayed.state(0.6f, 0.8f, 47 * kMs);
  delayed.repair->expire(200 * kMs);
  ASSERT_EQ(delayed.outputs.size(), 2u);
  EXPECT_EQ(delayed.outputs[0].tick, 4 * kMs);
  EXPECT_EQ(delayed.outputs[1].tick, 5 * kMs) << "a row handed on with the fallback keeps its stamp too";
}

TEST(StateContextRepair, DelayedLateTicksOfOneStepWaitTogether) {
  Recorder r(ContextMode::Delayed);
  r.state(0.3f, -0.4f, 10 * kMs);
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 12 * kMs);
  r.repair->onTick({0.1, 0.2, 0.7, 0.0}, {1, 1, 1, 0}, 25 * kMs);  // channel 2 came after max_wait
  EXPECT_EQ(r.repair->waiting(), 2u);
  r.state(0.6f, 0.8f, 60 * kMs);
  ASSERT_EQ(r.outputs.size(), 2u);
  EXPECT_EQ(r.outputs[0].tick, 12 * kMs);
  EXPECT_EQ(r.outputs[1].tick, 25 * kMs);
  EXPECT_EQ(r.outputs[1].effort, (std::vector<double>{0.1, 0.2, 0.7, 0.8f}));
}

TEST(StateContextRepair, DelayedStateJustBehindItsEffortsIsStillTheirs) {
  Recorder r(ContextMode::Delayed);
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 12 * kMs);  // no state yet
  r.state(0.3f, -0.4f, 15 * kMs);                                     // 3 ms later: s_t
  EXPECT_TRUE(r.outputs.empty());
  r.state(0.6f, 0.8f, 62 * kMs);  // s_{t+1}
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_EQ(r.outputs[0].effort, (std::vector<double>{0.1, 0.2, 0.6f, 0.8f}));
  EXPECT_EQ(r.outputs[0].causes, 0);
  // The next step's state is late again; the row before it would still take it as s_{t+1}.
  r.repair->onTick({0.0, 0.0, 0.0, 0.0}, {0, 0, 1, 1}, 112 * kMs);  // 62's state is 50 ms old: not fresh
  r.state(0.9f, 1.0f, 114 * kMs);
  r.state(1.1f, 1.2f, 164 * kMs);
  ASSERT_EQ(r.outputs.size(), 2u);
  EXPECT_EQ(r.outputs[1].tick, 112 * kMs);
  EXPECT_EQ(r.outputs[1].effort, (std::vector<double>{0.9f, 1.0f, 0.0, 0.0})) << "s_t is the state at 114 ms";
}

TEST(StateContextRepair, DelayedRowWithoutATransitionHoldsItsMissingChannels) {
  Recorder r(ContextMode::Delayed);
  r.state(0.3f, -0.4f, 10 * kMs);
  r.repair->onTick({0.1, 0.2, 0.3, 0.4}, {1, 1, 1, 1}, 12 * kMs);
  // s_{t+1} (60 ms) is lost: the next tick's state is 50 ms old, so it waits for a late s_t...
  r.repair->onTick({0.5, 0.6, 0.0, 0.0}, kLastTwoMissing, 62 * kMs);
  EXPECT_TRUE(r.outputs.empty());
  // ...and at 110 ms, 98 ms after the first tick (past maxRowWait) and 48 ms after the second (too late to be
  // its s_t), neither has a transition: both go out with their missing channels held.
  r.state(0.6f, 0.8f, 110 * kMs);
  ASSERT_EQ(r.outputs.size(), 2u);
  EXPECT_EQ(r.outputs[0].tick, 12 * kMs);
  EXPECT_EQ(r.outputs[0].causes, 0) << "a complete row needs no transition";
  EXPECT_EQ(r.outputs[1].tick, 62 * kMs);
  EXPECT_EQ(r.outputs[1].effort, (std::vector<double>{0.5, 0.6, 0.3, 0.4}));
  EXPECT_EQ(r.outputs[1].held, (std::vector<std::uint8_t>{0, 0, 1, 1}));
  EXPECT_EQ(r.outputs[1].causes, kNoTransition);
  EXPECT_EQ(r.repair->waiting(), 0u);
  // Before any state, a row waits too, and goes out held maxRowWait after its tick.
  Recorder fresh(ContextMode::Delayed);
  fresh.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 5 * kMs);
  fresh.repair->expire(80 * kMs);
  ASSERT_EQ(fresh.outputs.size(), 1u);
  EXPECT_EQ(fresh.outputs[0].effort, (std::vector<double>{0.1, 0.2, 0.0, 0.0}));
  EXPECT_EQ(fresh.outputs[0].causes, kNoTransition);
}

TEST(StateContextRepair, DelayedRowExpiresAfterMaxRowWait) {
  Recorder r(ContextMode::Delayed);
  r.state(0.3f, -0.4f, 10 * kMs);
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 12 * kMs);
  r.repair->expire(86 * kMs);
  EXPECT_TRUE(r.outputs.empty());
  r.repair->expire(87 * kMs);  // 75 ms after the tick
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_EQ(r.outputs[0].tick, 12 * kMs);
  EXPECT_EQ(r.outputs[0].causes, kNoTransition);
  // a state arriving afterwards finds nothing waiting
  r.state(0.6f, 0.8f, 100 * kMs);
  EXPECT_EQ(r.outputs.size(), 1u);
}

TEST(StateContextRepair, DelayedQueueFullPublishesTheOldest) {
  Recorder r(ContextMode::Delayed);
  r.state(0.3f, -0.4f, 10 * kMs);
  for (int k = 0; k < 5; ++k) r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, (11 + k) * kMs);
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_EQ(r.outputs[0].tick, 11 * kMs);
  EXPECT_EQ(r.outputs[0].causes, kNoTransition);
  r.state(0.6f, 0.8f, 60 * kMs);
  ASSERT_EQ(r.outputs.size(), 5u);
  for (std::size_t k = 1; k < 5; ++k) EXPECT_EQ(r.outputs[k].causes, 0);
}

TEST(StateContextRepair, DelayedClockGoingBackHandsOnTheWaitingRows) {
  Recorder r(ContextMode::Delayed);
  r.state(0.3f, -0.4f, 5000 * kMs);
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 5002 * kMs);
  // a looping bag: the time is back at 1 s, where the row would wait (and the state be fresh) for 4 s
  r.repair->clockWentBack(1000 * kMs);
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_EQ(r.outputs[0].causes, kNoTransition);
  r.repair->onTick({0.1, 0.2, 0.0, 0.0}, kLastTwoMissing, 1001 * kMs);
  r.state(0.6f, 0.8f, 1003 * kMs);  // within lateStateWithin: its s_t, though the clock moved back past 5000
  r.state(0.9f, 1.0f, 1013 * kMs);
  ASSERT_EQ(r.outputs.size(), 2u);
  EXPECT_EQ(r.outputs[1].causes, 0) << "the next state is the row's late s_t, the one after its s_{t+1}";
}

TEST(StateContextRepair, DelayedCorimpSeqRepairsEachRowWithTheStepAfterItAsOffline) {
  const Eigen::Index rows = 300;
  const test::SmoothWalk walk(rows);
  auto model = walk.fittedCorimpSeq("next_step", 20);
  const MatrixF offline = model->imputeEpisodes(walk.gappy, walk.mask, walk.state, Episodes{});
  StateContextRepair::Timing timing{20 * kMs, 5 * kMs, 15 * kMs};
  std::vector<TimeNs> stamps;
  std::vector<double> repaired;
  StateContextRepair* live = nullptr;
  StateContextRepair repair(std::move(model), 3, 2, ContextMode::Delayed, StdGate{}, timing, [&](TimeNs stamp) {
    stamps.push_back(stamp);
    repaired.push_back(live->repair().effort()[1]);
  });
  live = &repair;
  for (Eigen::Index i = 0; i < rows; ++i) {
    const TimeNs t = (100 + 10 * i) * kMs;  // 100 Hz
    repair.state() = walk.state.row(i);
    repair.onState(t);
    repair.onTick(walk.values(i), walk.observed(i), t + kMs, 5000 + i);
    ASSERT_EQ(stamps.size(), static_cast<std::size_t>(i)) << "a row went out before its next step came";
    ASSERT_EQ(repair.waiting(), 1u);
  }
  repair.expire((100 + 10 * rows + 20) * kMs);  // the last row's next step never comes: the past alone
  ASSERT_EQ(stamps.size(), static_cast<std::size_t>(rows));
  std::size_t dropped = 0;
  for (Eigen::Index i = 0; i < rows - 1; ++i) {
    EXPECT_EQ(stamps[i], 5000 + i);
    if (walk.mask(i, 1)) continue;
    ++dropped;
    EXPECT_FLOAT_EQ(static_cast<float>(repaired[i]), offline(i, 1)) << "row " << i;
  }
  EXPECT_GT(dropped, 50u);
}

TEST(StateContextRepair, DelayedNextStepTicksAllocateNothing) {
  const test::SmoothWalk walk(64);
  auto model = walk.fittedCorimpSeq("next_step", 1, 8);
  EXPECT_EQ(model->windowLookahead(), 1);
  std::size_t repaired = 0;
  StateContextRepair repair(std::move(model), 3, 2, ContextMode::Delayed, StdGate{},
                            StateContextRepair::Timing{20 * kMs, 5 * kMs, 15 * kMs},
                            [&repaired](TimeNs) { ++repaired; });
  std::vector<std::vector<double>> values;
  std::vector<std::vector<std::uint8_t>> observed;
  for (Eigen::Index i = 0; i < 64; ++i) {
    values.push_back(walk.values(i));
    observed.push_back(walk.observed(i));
  }
  test::expectCounterSeesAllocations();
  const long allocations = test::allocationsDuring([&] {
    for (int step = 0; step < 300; ++step) {  // past the window's 64 rows
      const TimeNs t = step * 10 * kMs;
      repair.state() = walk.state.row(step % 64);
      repair.onState(t);
      repair.onTick(values[step % 64], observed[step % 64], t + kMs);
      if (step % 9 == 0) repair.expire(t + 30 * kMs);  // a next step that does not come
    }
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(repaired, 290u);
}

TEST(StateContextRepair, TicksAllocateNothing) {
  for (const ContextMode mode : {ContextMode::Causal, ContextMode::Delayed}) {
    StateContextRepair::Timing timing{20 * kMs, 5 * kMs, 75 * kMs};
    std::size_t repaired = 0;
    StateContextRepair repair(std::make_unique<test::ContextEchoImputer>(std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f}), 4,
                              2, mode, StdGate{0.25, HighStdFallback::Zero}, timing,
                              [&repaired](TimeNs) { ++repaired; });
    const std::vector<double> values = {0.1, 0.2, 0.3, 0.4};
    const std::vector<std::uint8_t> lateMask = {1, 1, 1, 0};
    test::expectCounterSeesAllocations();
    const long allocations = test::allocationsDuring([&] {
      for (int step = 0; step < 300; ++step) {
        const TimeNs t = step * 50 * kMs;
        if (step % 7 != 3) {  // some states lost
          repair.state() << 0.01f * step, -0.01f * step;
          repair.onState(t);
        }
        repair.onTick(values, kLastTwoMissing, t + 2 * kMs);
        if (step % 5 == 0) repair.onTick(values, lateMask, t + 15 * kMs);  // a late tick
        repair.expire(t + 30 * kMs);
      }
    });
    EXPECT_EQ(allocations, 0) << (mode == ContextMode::Causal ? "causal" : "delayed");
    EXPECT_GT(repaired, 300u);
  }
}

}  // namespace
}  // namespace corimp
