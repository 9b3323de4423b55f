// When the live repair ticks, on a fake clock and without ROS: the step rules imputer_node follows (a storm, two
// steps at once, a clock that goes back, copies, late values, waiting for the state, the watchdog). The
// rostests in ros/test_imputer_node.cpp keep one end-to-end case of each; here the same cases run to the
// nanosecond, with no wall-clock window to flake on a loaded machine.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "allocation_counter.h"
#include "corimp/stream/repair_status.h"
#include "corimp/stream/step_assembler.h"
#include "live_repair_fixtures.h"

namespace corimp {
namespace {

const TimeNs kMs = 1000000;
const TimeNs kStart = 10000 * kMs;  // ROS time 10 s, as the rostests' sim clock starts
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The node around a StepAssembler: a fake clock (ROS and steady time move together, unless the test sets ROS
/// time back), the alarm as PollAlarm rings it, and every repaired row recorded.
struct FakeNode {
  struct Output {
    TimeNs stamp;
    std::vector<double> effort;
    std::vector<std::uint8_t> imputed;
  };

  /// 3 channels at 100 Hz (the rostests' defaults: stale_after 5 ms, max_wait 2.5 ms, wait_window 30 ms);
  /// `contextDim` > 0: states of that width, repaired by the echo model, which fills a missing channel with
  /// state column j
  explicit FakeNode(ActionSource input = ActionSource::Float64Topics, std::size_t contextDim = 0) {
    const TimeNs staleAfter = 5 * kMs, maxWait = kMs * 5 / 2;
    std::unique_ptr<Imputer> model;
    if (contextDim > 0) {
      model = std::make_unique<test::ContextEchoImputer>();
    } else {
      model = test::threeChannelMean();
    }
    StateContextRepair::Timing timing;
    timing.stateFreshFor = staleAfter;
    timing.lateStateWithin = maxWait;
    timing.maxRowWait = 15 * kMs;
    repair = std::make_unique<StateContextRepair>(std::move(model), 3, contextDim, ContextMode::Causal, StdGate{},
                                                  timing, [this](TimeNs stamp) {
                                                    ++repaired;
                                                    if (!record) return;
                                                    const LiveRepair& r = repair->repair();
                                                    outputs.push_back({stamp, r.effort(), r.imputed()});
                                                  });
    StepRules rules;
    rules.input = input;
    rules.channels = 3;
    rules.contextDim = contextDim;
    rules.rate = 100.0;
    rules.staleAfter = staleAfter;
    rules.maxWait = maxWait;
    rules.waitWindow = 30 * kMs;
    rules.queueSize = 4;
    assembler = std::make_unique<StepAssembler>(rules, *repair);
  }

  StreamTime now() const { return {ros, steady}; }
  /// the time moves on to `ros` + `by`, the alarm ringing at each deadline passed on the way
  void wait(TimeNs by) {
    const TimeNs endSteady = steady + by;
    while (true) {
      const TimeNs dueSteady = std::min(watchdogAt == kNever ? kNever : steady + (watchdogAt - ros), windowAt);
      if (dueSteady > endSteady) break;
      ros += dueSteady - steady;
      steady = dueSteady;
      ring();
    }
    ros += endSteady - steady;
    steady = endSteady;
  }
  /// ROS time goes back by `by` (a bag looping); PollAlarm rings then, so a deadline does not fall out of reach
  void clockBack(TimeNs by) {
    ros -= by;
    ring();
  }
  void ring() {
    if (watchdogAt != kNever && ros >= watchdogAt) watchdogAt = kNever;  // each setting rings once
    if (windowAt != kNever && steady >= windowAt) windowAt = kNever;
    follow(assembler->onDeadline(now()));
  }
  void follow(const StepWakeups& wakeups) {
    if (wakeups.watchdogAt != StepWakeups::kUnchanged) watchdogAt = wakeups.watchdogAt;
    if (wakeups.windowEndsAt != StepWakeups::kUnchanged) windowAt = wakeups.windowEndsAt;
    jumps += wakeups.clockWentBackBy > 0 ? 1 : 0;
  }

  void effort(std::size_t channel, double value) { follow(assembler->onEffort(now(), channel, value)); }
  /// one message per channel, in channel order, all at this time
  void step(const std::vector<double>& values) {
    for (std::size_t j = 0; j < values.size(); ++j) effort(j, values[j]);
  }
  void group(const std::vector<double>& values, const std::vector<std::uint8_t>& present = {1, 1, 1}) {
    follow(assembler->onGroupCommand(now(), values, present));
  }
  void state(const std::array<float, 3>& row, TimeNs stamp) {
    follow(assembler->onState(now(), stamp, [&row](Eigen::Ref<RowVectorF> out) {
      for (Eigen::Index i = 0; i < out.size(); ++i) out[i] = row[static_cast<std::size_t>(i)];
    }));
  }
  /// two steps, so every channel is live (heard from within wait_window): the first values of a node that
  /// has heard nothing tick as they come
  void warmUp() {
    step({0.0, 0.0, 0.0});
    wait(10 * kMs);
    step({0.0, 0.0, 0.0});
    outputs.clear();
  }

  static constexpr TimeNs kNever = std::numeric_limits<TimeNs>::max();
  std::unique_ptr<StateContextRepair> repair;
  std::unique_ptr<StepAssembler> assembler;
  std::vector<Output> outputs;
  bool record = true;  ///< false: count the repaired rows only (recording allocates)
  std::size_t repaired = 0;
  TimeNs ros = kStart, steady = 1 * kMs;
  TimeNs watchdogAt = kNever, windowAt = kNever;
  int jumps = 0;
};

const std::vector<std::uint8_t> kNoneImputed = {0, 0, 0};

TEST(StepAssembler, AStepTicksOnceEveryLiveChannelHasSentIt) {
  FakeNode node;
  node.effort(0, 0.1);
  EXPECT_EQ(node.outputs.size(), 1u) << "a node that has heard nothing waits for nothing";
  node.warmUp();
  node.wait(10 * kMs);
  node.effort(0, 0.4);
  node.effort(1, 0.5);
  EXPECT_TRUE(node.outputs.empty()) << "a live channel's value is missing, and the step ticked without it";
  node.effort(2, 0.6);
  ASSERT_EQ(node.outputs.size(), 1u);
  EXPECT_EQ(node.outputs[0].effort, (std::vector<double>{0.4, 0.5, 0.6}));
  EXPECT_EQ(node.outputs[0].imputed, kNoneImputed);
  EXPECT_EQ(node.outputs[0].stamp, node.ros) << "a Float64 step carries its tick time";
}

TEST(StepAssembler, ALateChannelIsRepairedOnceMaxWaitIsOverAndItsLateValueIsNoStepOfItsOwn) {
  FakeNode node;
  node.warmUp();
  node.wait(10 * kMs);
  node.effort(0, 0.4);
  node.effort(1, 0.5);
  node.wait(2 * kMs);
  EXPECT_TRUE(node.outputs.empty()) << "ticked before max_wait (2.5 ms) was over";
  node.wait(1 * kMs);
  ASSERT_EQ(node.outputs.size(), 1u) << "max_wait passed without a tick";
  EXPECT_EQ(node.outputs[0].effort, (std::vector<double>{0.4, 0.5, -0.25})) << "j2 is the mean model's -0.25";
  EXPECT_EQ(node.outputs[0].imputed, (std::vector<std::uint8_t>{0, 0, 1}));
  node.effort(2, 0.6);  // 0.5 ms after the tick that went without it
  EXPECT_EQ(node.outputs.size(), 1u) << "the late value made a step of its own";
  node.wait(9 * kMs);
  node.step({0.7, 0.8, 0.9});
  ASSERT_EQ(node.outputs.size(), 2u);
  EXPECT_EQ(node.outputs[1].effort, (std::vector<double>{0.7, 0.8, 0.9})) << "j2 lags a step behind the others";
}

TEST(StepAssembler, AStormingChannelTicksOncePerStep) {
  // j0 sends five messages a step, after the others, 0.3 ms apart, within max_wait (2.5 ms)
  FakeNode node;
  const auto step = [&node](double value) {
    node.effort(1, value);
    node.effort(2, -value);
    for (int i = 0; i < 5; ++i) {
      node.wait(kMs * 3 / 10);
      node.effort(0, value + 0.01 * i);
    }
    node.wait(kMs * 85 / 10);  // a max_wait window opened, if any, is over
  };
  for (int k = 1; k <= 3; ++k) step(0.1 * k);  // the first steps teach the assembler that j0 storms
  node.outputs.clear();
  for (int k = 1; k <= 5; ++k) step(0.1 * k);
  ASSERT_EQ(node.outputs.size(), 5u) << "one output per step, whatever the storm";
  for (std::size_t k = 0; k < node.outputs.size(); ++k)
    EXPECT_EQ(node.outputs[k].imputed, kNoneImputed) << "step " << k;
  EXPECT_TRUE(node.assembler->buffer().storming(0));
}

TEST(StepAssembler, TwoStepsThatArriveTogetherAreTwoTicksInOrder) {
  // roscpp hands each topic's queue over whole: both values of j0, then both of j1, then j2's
  FakeNode node;
  node.warmUp();
  for (int k = 0; k < 3; ++k) {
    node.wait(10 * kMs);
    node.outputs.clear();
    const double a = 0.1 * (k + 1), b = 10.0 + a;
    for (std::size_t j = 0; j < 3; ++j) {
      node.effort(j, a + j);
      node.effort(j, b + j);
    }
    ASSERT_EQ(node.outputs.size(), 2u) << "step " << k;
    EXPECT_EQ(node.outputs[0].effort, (std::vector<double>{a, a + 1, a + 2})) << "step " << k;
    EXPECT_EQ(node.outputs[1].effort, (std::vector<double>{b, b + 1, b + 2})) << "step " << k;
    EXPECT_EQ(node.outputs[0].imputed, kNoneImputed);
    EXPECT_EQ(node.outputs[1].imputed, kNoneImputed);
  }
  node.wait(9 * kMs);
  EXPECT_EQ(node.outputs.size(), 2u) << "a step ticked twice";
}

TEST(StepAssembler, TheWatchdogTicks1Point5PeriodsAfterTheLastStepThenEveryPeriodButNotBeforeTheFirst) {
  FakeNode node;
  node.wait(100 * kMs);
  EXPECT_TRUE(node.outputs.empty()) << "the watchdog ticked before the first input";
  node.warmUp();
  const TimeNs last = node.ros;
  node.assembler->events().reset();
  node.wait(15 * kMs - 1);
  EXPECT_TRUE(node.outputs.empty());
  node.wait(1);
  ASSERT_EQ(node.outputs.size(), 1u) << "no tick 15 ms after the last step";
  EXPECT_EQ(node.outputs[0].stamp, last + 15 * kMs);
  EXPECT_EQ(node.outputs[0].imputed, (std::vector<std::uint8_t>{1, 1, 1})) << "stale_after (5 ms) is long past";
  node.wait(20 * kMs);
  ASSERT_EQ(node.outputs.size(), 3u) << "then once a period (10 ms)";
  EXPECT_EQ(node.outputs[2].stamp, last + 35 * kMs);
  EXPECT_EQ(node.assembler->events().ticksWithoutInput(), 3u);
}

TEST(StepAssembler, AClockThatGoesBackStartsOver) {
  FakeNode node;
  node.warmUp();
  // ROS time goes back 5 s (a bag looping) and j1 stops: its last message is now 5 s in the future, which must
  // not make it look fresh (it would pass 0.2 through as observed until the clock caught up)
  node.clockBack(5000 * kMs);
  EXPECT_EQ(node.jumps, 1);
  EXPECT_TRUE(node.outputs.empty()) << "the jump itself ticked";
  node.effort(0, 0.4);
  node.effort(2, 0.6);
  node.wait(3 * kMs);  // max_wait: j1 was live, so the step waited for it
  ASSERT_EQ(node.outputs.size(), 1u);
  EXPECT_EQ(node.outputs[0].effort, (std::vector<double>{0.4, 0.5, 0.6}));
  EXPECT_EQ(node.outputs[0].imputed, (std::vector<std::uint8_t>{0, 1, 0}));
  // back again while nothing arrives: the watchdog's deadline is now 5 s ahead, and must still come
  node.outputs.clear();
  node.clockBack(5000 * kMs);
  EXPECT_EQ(node.jumps, 2);
  const TimeNs back = node.ros;
  node.wait(25 * kMs);
  ASSERT_EQ(node.outputs.size(), 2u) << "the watchdog stayed silent after the clock went back";
  EXPECT_EQ(node.outputs[0].stamp, back + 15 * kMs);
  EXPECT_EQ(node.outputs[1].stamp, back + 25 * kMs);
  EXPECT_EQ(node.outputs[0].imputed, (std::vector<std::uint8_t>{1, 1, 1}));
  EXPECT_EQ(node.assembler->events().clockJumps(), 2u);
}

TEST(StepAssembler, CopiesOfAGroupCommandWithinHalfAPeriodAreOneStep) {
  FakeNode node(ActionSource::Float64MultiArray);
  node.group({0.1, 0.2, 0.3});
  node.wait(2 * kMs);
  node.group({0.1, 0.2, 0.3});
  node.wait(2 * kMs);
  node.group({0.1, kNaN, 0.3}, {1, 0, 1});  // the same array less a joint is another step
  ASSERT_EQ(node.outputs.size(), 2u) << "a copy within half a period ticked";
  EXPECT_EQ(node.assembler->repeatedGroupCommands(), 1u);
  EXPECT_EQ(node.outputs[1].imputed, (std::vector<std::uint8_t>{0, 1, 0}));
  node.wait(10 * kMs);
  node.group({0.1, kNaN, 0.3}, {1, 0, 1});  // the same values a period later: a step that holds its command
  EXPECT_EQ(node.outputs.size(), 3u);
}

TEST(StepAssembler, AStepWaitsForALiveStateUpToMaxWait) {
  FakeNode node(ActionSource::Float64MultiArray, 3);
  node.state({1.0f, 2.0f, 3.0f}, node.ros);
  node.group({0.1, 0.2, 0.3});
  ASSERT_EQ(node.outputs.size(), 1u);
  node.wait(10 * kMs);
  // the commands are taken before the state sent ahead of them (roscpp reads sockets in fd order)
  node.group({0.1, kNaN, 0.3}, {1, 0, 1});
  EXPECT_EQ(node.outputs.size(), 1u) << "the step ticked before its state";
  node.wait(kMs);
  node.state({4.0f, 5.0f, 6.0f}, node.ros);
  ASSERT_EQ(node.outputs.size(), 2u) << "the state did not complete the step";
  EXPECT_EQ(node.outputs[1].effort[1], 5.0) << "repaired from the state before";
  // a state that never comes: the step goes out once max_wait is over, with the last state
  node.wait(9 * kMs);
  node.group({0.1, kNaN, 0.3}, {1, 0, 1});
  node.wait(2 * kMs);
  EXPECT_EQ(node.outputs.size(), 2u);
  node.wait(1 * kMs);
  ASSERT_EQ(node.outputs.size(), 3u) << "max_wait passed without a tick";
  EXPECT_EQ(node.outputs[2].effort[1], 5.0);
}

TEST(StepAssembler, AStateStampedBeforeTheNewestIsIgnoredAndACopyCompletesNoStep) {
  FakeNode node(ActionSource::Float64MultiArray, 3);
  node.state({1.0f, 2.0f, 3.0f}, node.ros);
  node.group({0.1, 0.2, 0.3});
  node.wait(10 * kMs);
  node.state({4.0f, 5.0f, 6.0f}, node.ros);
  node.state({7.0f, 8.0f, 9.0f}, node.ros - 20 * kMs);  // an older state that arrived late
  EXPECT_EQ(node.assembler->events().contextOutOfOrder(), 1u);
  node.group({0.1, kNaN, 0.3}, {1, 0, 1});
  ASSERT_EQ(node.outputs.size(), 2u);
  EXPECT_EQ(node.outputs[1].effort[1], 5.0) << "the repair used the late, older state";
  // the same state again (a sender repeating itself) after this step's tick is no next step's state
  node.state({4.0f, 5.0f, 6.0f}, node.ros);
  node.wait(10 * kMs);
  node.group({0.1, kNaN, 0.3}, {1, 0, 1});
  EXPECT_EQ(node.outputs.size(), 2u) << "a copy of the last state let the next step tick before its own";
}

TEST(StepAssembler, EachJointStateIsATickCarryingItsStamp) {
  FakeNode node(ActionSource::JointStateEffort);
  const TimeNs stamp = 777 * kMs;
  node.follow(node.assembler->onJointState(node.now(), {0.1, 0.0, 0.3}, {1, 0, 1}, stamp));
  node.follow(node.assembler->onJointState(node.now(), {0.1, 0.2, 0.3}, {1, 1, 1}, stamp + 10 * kMs));
  ASSERT_EQ(node.outputs.size(), 2u);
  EXPECT_EQ(node.outputs[0].stamp, stamp);
  EXPECT_EQ(node.outputs[0].imputed, (std::vector<std::uint8_t>{0, 1, 0})) << "a joint the message lacks";
  EXPECT_EQ(node.outputs[1].stamp, stamp + 10 * kMs);
  EXPECT_EQ(node.assembler->missingTicks(1), 1u);
}

TEST(StepAssembler, StepsAllocateNothing) {
  for (const ActionSource input : {ActionSource::Float64Topics, ActionSource::Float64MultiArray}) {
    FakeNode node(input, 3);
    node.record = false;
    std::vector<double> values = {0.0, kNaN, 0.3};
    const std::vector<std::uint8_t> present = {1, 0, 1};
    const auto step = [&](int k) {
      node.state({0.1f * static_cast<float>(k), 0.2f, 0.3f}, node.ros);
      values[0] = 0.1 * k;
      if (input == ActionSource::Float64Topics) {
        for (std::size_t j = 0; j < values.size(); ++j) node.effort(j, values[j]);
      } else {
        node.group(values, present);
      }
      node.wait(10 * kMs);
    };
    for (int k = 0; k < 3; ++k) step(k);  // warm-up
    test::expectCounterSeesAllocations();
    const std::size_t before = node.repaired;
    const long allocations = test::allocationsDuring([&] {
      for (int k = 3; k < 20; ++k) step(k);
      node.wait(50 * kMs);  // and watchdog ticks
    });
    EXPECT_EQ(allocations, 0) << (input == ActionSource::Float64Topics ? "float64" : "float64_multi_array");
    EXPECT_GE(node.repaired - before, 20u);
  }
}

TEST(RepairStatus, WarnsBeforeTheFirstTickInAPeriodWithoutOneAndNamesWhatHappened) {
  FakeNode node;
  RepairTotals totals;
  const RepairStatusNames names{{"j0", "j1", "j2"}, "", ContextMode::Causal, false, 30 * kMs};
  const auto value = [](const RepairStatus& status, const std::string& key) {
    for (const auto& [k, v] : status.values)
      if (k == key) return v;
    return std::string("(none)");
  };
  RepairStatus status = repairStatus(*node.assembler, totals, names, 0);
  EXPECT_TRUE(status.warn);
  EXPECT_EQ(status.message, "no tick yet");
  node.warmUp();
  node.wait(10 * kMs);
  node.effort(0, 0.4);
  node.effort(1, 0.5);
  node.wait(3 * kMs);  // j2 late: repaired
  totals.published(kHighStd, 0.002);
  status = repairStatus(*node.assembler, totals, names, 0);
  EXPECT_TRUE(status.warn) << status.message;
  EXPECT_NE(status.message.find("j2"), std::string::npos) << status.message;
  EXPECT_EQ(value(status, "ticks"), std::to_string(node.assembler->ticks()));
  EXPECT_EQ(value(status, "fallback ticks max_std"), "1");
  EXPECT_EQ(value(status, "latency max s"), "0.002");
  EXPECT_EQ(value(status, "bad group commands"), "(none)") << "a group command counter for Float64 inputs";
  node.assembler->events().reset();
  totals.startPeriod();
  status = repairStatus(*node.assembler, totals, names, 0);
  EXPECT_TRUE(status.warn);
  EXPECT_EQ(status.message, "no tick this period");
  EXPECT_EQ(value(status, "latency max s"), "0");
}

}  // namespace
}  // namespace corimp
