// The live repair tick without ROS: observed channels pass through bit-exact, dropped ones get the
// model's value (and its standard deviation), a missing set CORIMP was not trained for falls back to
// hold-last-value, so does a value less sure than max_std (or it is zeroed), no output is ever NaN, and
// after the warm-up a tick allocates nothing (malloc is counted in this executable; every method's row
// path is checked alone in test_imputer_rows).
// Also the channel staleness rule, the per-period event counters of /diagnostics and the dropper's mask stream.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "allocation_counter.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/missing/mask_generator.h"
#include "corimp/stream/channel_buffer.h"
#include "corimp/stream/live_repair.h"
#include "corimp/stream/mask_stream.h"
#include "corimp/stream/repair_events.h"
#include "live_repair_fixtures.h"

namespace corimp {
namespace {

using test::ContextEchoImputer;
using test::linearCorimp;
using test::threeChannelMean;

TEST(LiveRepair, ObservedPassThroughBitExactAndDroppedGetTheMean) {
  LiveRepair repair(threeChannelMean(), 3);  // means 0.5, 0.5, -0.25
  // 0.1 and 1/3 are not floats: a pass-through via float would change them.
  repair.repair({0.1, 123.0, 1.0 / 3.0}, {1, 0, 1});
  EXPECT_EQ(repair.effort()[0], 0.1);
  EXPECT_EQ(repair.effort()[2], 1.0 / 3.0);
  EXPECT_EQ(repair.effort()[1], 0.5);
  EXPECT_EQ(repair.imputed(), (std::vector<std::uint8_t>{0, 1, 0}));
  EXPECT_EQ(repair.held(), (std::vector<std::uint8_t>{0, 0, 0}));
  EXPECT_FALSE(repair.fallback());
}

TEST(LiveRepair, WrongChannelCountIsAnErrorAtConstruction) {
  EXPECT_THROW(LiveRepair(threeChannelMean(), 4), std::exception);
}

TEST(LiveRepair, CorimpRepairsTheTrainedMissingSetAndMatchesBatchImpute) {
  auto model = linearCorimp();
  const CorimpImputer& corimp = *model;
  ASSERT_EQ(corimp.inputDims(), (std::vector<Eigen::Index>{0, 1}));
  MatrixF batch(1, 4);
  batch << 0.4f, -0.2f, 0.0f, 0.0f;
  ActionMask batchMask(1, 4);
  batchMask << 1, 1, 0, 0;
  const MatrixF expected = corimp.impute(batch, batchMask, MatrixF(1, 0));
  LiveRepair repair(std::move(model), 4);
  repair.repair({0.4, -0.2, 0.0, 0.0}, {1, 1, 0, 0});
  EXPECT_NEAR(repair.effort()[2], 0.1, 0.05);
  EXPECT_NEAR(repair.effort()[3], 0.3, 0.05);
  EXPECT_NEAR(repair.effort()[2], expected(0, 2), 1e-6);
  EXPECT_NEAR(repair.effort()[3], expected(0, 3), 1e-6);
  EXPECT_FALSE(repair.fallback());
}

TEST(LiveRepair, UnknownMissingSetHoldsTheModelInputAndStillUsesTheModel) {
  LiveRepair repair(linearCorimp(), 4);
  // Before any observation the held value is 0.0 (what an effort controller commands at start).
  repair.repair({0.0, 0.0, 0.0, 0.0}, {0, 1, 0, 1});
  EXPECT_EQ(repair.effort()[0], 0.0);
  EXPECT_TRUE(repair.fallback());
  repair.repair({0.6, 0.2, 0.4, 0.2}, {1, 1, 1, 1});
  EXPECT_FALSE(repair.fallback());
  // dim 0 (a model input) drops: held at 0.6, then dims 2, 3 come from the model given a0 = 0.6.
  repair.repair({std::numeric_limits<double>::quiet_NaN(), 0.2, 0.0, 0.0}, {0, 1, 0, 0});
  EXPECT_TRUE(repair.fallback());
  EXPECT_EQ(repair.effort()[0], 0.6);
  EXPECT_EQ(repair.held(), (std::vector<std::uint8_t>{1, 0, 0, 0}));
  EXPECT_EQ(repair.imputed(), (std::vector<std::uint8_t>{1, 0, 1, 1}));
  EXPECT_NEAR(repair.effort()[2], 0.4, 0.05);
  EXPECT_NEAR(repair.effort()[3], 0.2, 0.05);
  for (double e : repair.effort()) EXPECT_TRUE(std::isfinite(e));
  // Everything missing: the inputs are held, the outputs still modelled; never NaN.
  repair.repair({0.0, 0.0, 0.0, 0.0}, {0, 0, 0, 0});
  for (double e : repair.effort()) EXPECT_TRUE(std::isfinite(e));
  EXPECT_EQ(repair.effort()[1], 0.2);
}

TEST(LiveRepair, StdIsTheModelsOnFilledChannelsAndZeroOnObservedOnes) {
  LiveRepair repair(std::make_unique<ContextEchoImputer>(std::vector<float>{0.1f, 0.2f, 0.3f}), 3);
  repair.repair({0.4, 0.0, 0.0}, {1, 0, 0});
  EXPECT_EQ(repair.effort(), (std::vector<double>{0.4, 0.5, 0.5}));
  EXPECT_EQ(repair.stdDev(), (std::vector<double>{0.0, 0.2f, 0.3f}));
  EXPECT_FALSE(repair.fallback());
  // a model without standard deviations: 0 everywhere
  LiveRepair mean(threeChannelMean(), 3);
  mean.repair({0.1, 0.0, 0.0}, {1, 0, 0});
  EXPECT_EQ(mean.stdDev(), (std::vector<double>{0.0, 0.0, 0.0}));
}

TEST(LiveRepair, MaxStdHoldsOrZeroesTheUnsureChannelsAndFlagsAFallback) {
  for (const HighStdFallback fallback : {HighStdFallback::Hold, HighStdFallback::Zero}) {
    StdGate gate;
    gate.maxStd = 0.25;  // channel 1 (0.2) passes, channel 2 (0.3) does not
    gate.fallback = fallback;
    LiveRepair repair(std::make_unique<ContextEchoImputer>(std::vector<float>{0.1f, 0.2f, 0.3f}), 3, 0, gate);
    repair.repair({0.4, -0.6, 0.7}, {1, 1, 1});
    EXPECT_FALSE(repair.fallback());
    repair.repair({0.4, 0.0, 0.0}, {1, 0, 0});
    const double expected = fallback == HighStdFallback::Zero ? 0.0 : 0.7;
    EXPECT_EQ(repair.effort(), (std::vector<double>{0.4, 0.5, expected}));
    EXPECT_EQ(repair.held(), (std::vector<std::uint8_t>{0, 0, 1}));
    EXPECT_EQ(repair.imputed(), (std::vector<std::uint8_t>{0, 1, 1}));
    EXPECT_EQ(repair.fallbackCauses(), kHighStd);
    EXPECT_EQ(repair.stdDev()[2], 0.3f) << "the std that caused the fallback is still reported";
  }
}

TEST(LiveRepair, MaxStdForAModelWithoutStdIsAnError) {
  StdGate gate;
  gate.maxStd = 0.5;
  try {
    LiveRepair repair(threeChannelMean(), 3, 0, gate);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("max_std"), std::string::npos) << e.what();
  }
  gate.maxStd = -1.0;
  EXPECT_THROW(LiveRepair(std::make_unique<ContextEchoImputer>(std::vector<float>{0.1f, 0.1f, 0.1f}), 3, 0, gate),
               std::exception);
}

TEST(LiveRepair, HoldMissingHoldsEveryMissingChannelAsAFallback) {
  LiveRepair repair(threeChannelMean(), 3);
  repair.holdMissing({0.2, 0.3, 0.4}, {1, 1, 1}, kNoTransition);
  EXPECT_FALSE(repair.fallback());
  repair.holdMissing({0.0, 0.9, 0.0}, {0, 1, 0}, kNoTransition);
  EXPECT_EQ(repair.effort(), (std::vector<double>{0.2, 0.9, 0.4}));
  EXPECT_EQ(repair.held(), (std::vector<std::uint8_t>{1, 0, 1}));
  EXPECT_EQ(repair.fallbackCauses(), kNoTransition);
  EXPECT_NE(fallbackCauseText(kNoTransition | kHighStd).find("max_std"), std::string::npos);
}

TEST(LiveRepair, TickAllocatesNothingAfterWarmUp) {
  std::vector<std::unique_ptr<LiveRepair>> repairs;
  repairs.push_back(std::make_unique<LiveRepair>(threeChannelMean(), 3));
  repairs.push_back(std::make_unique<LiveRepair>(linearCorimp(), 4));
  StdGate gate;
  gate.maxStd = 0.25;
  repairs.push_back(std::make_unique<LiveRepair>(
      std::make_unique<ContextEchoImputer>(std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f}), 4, 2, gate));
  // corimp_ctx with its sigma head, gated: the warm-up must size imputeRowWithStd's buffers too
  ImputerSettings settings;
  settings.uncertainty = "gaussian";
  settings.max_epochs = 2;
  settings.context_hidden = 16;
  auto sigmaModel = std::make_unique<ContextCorimpImputer>(contextCorimpConfig(settings));
  MatrixF actions = MatrixF::Random(256, 4) * 0.5f;
  ActionMask mask = ActionMask::Ones(256, 4);
  for (Eigen::Index i = 0; i < 256; i += 2) mask(i, i % 4) = 0;
  sigmaModel->fit((mask.array() != 0).select(actions, 0.0f), mask, MatrixF::Random(256, 3));
  gate.maxStd = 1e-6;  // every filled value falls back
  repairs.push_back(std::make_unique<LiveRepair>(std::move(sigmaModel), 4, 3, gate));
  // corimp_seq for a causal node: its window of recent rows moves without allocating once full
  ImputerSettings causal;
  causal.time_view = "past";
  causal.max_epochs = 2;
  causal.context_hidden = 16;
  auto seqModel = makeImputer("corimp_seq", causal);
  seqModel->fit((mask.array() != 0).select(actions, 0.0f), mask, MatrixF::Random(256, 3));
  repairs.push_back(std::make_unique<LiveRepair>(std::move(seqModel), 4, 3));
  causal.sequence_model = "ridge";  // and with its ridge map
  auto ridgeModel = makeImputer("corimp_seq", causal);
  ridgeModel->fit((mask.array() != 0).select(actions, 0.0f), mask, MatrixF::Random(256, 3));
  repairs.push_back(std::make_unique<LiveRepair>(std::move(ridgeModel), 4, 3));
  auto holdModel = makeImputer("hold_last");  // hold-last through the same window
  holdModel->fit((mask.array() != 0).select(actions, 0.0f), mask, MatrixF());
  repairs.push_back(std::make_unique<LiveRepair>(std::move(holdModel), 4));
  const std::vector<double> values = {0.3, -0.1, 0.2, 0.4};
  test::expectCounterSeesAllocations();
  // Every mask (the trained set, a fallback set, all missing, all observed), prepared before counting.
  for (const auto& repair : repairs) {
    const std::size_t n = repair->channels();
    std::vector<std::vector<std::uint8_t>> masks;
    for (std::uint32_t bits = 0; bits < (1u << n); ++bits) {
      masks.emplace_back(n);
      for (std::size_t j = 0; j < n; ++j) masks.back()[j] = (bits >> j) & 1u;
    }
    const std::vector<double> row(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n));
    const long allocations = test::allocationsDuring([&] {
      for (int tick = 0; tick < 1000; ++tick) repair->repair(row, masks[tick % masks.size()]);
    });
    EXPECT_EQ(allocations, 0) << repair->imputer().name();
  }
}

TEST(LiveRepair, CorimpSeqRepairsEachTickFromTheRowsBeforeItAsOffline) {
  const Eigen::Index rows = 400;
  const test::SmoothWalk walk(rows);
  auto model = walk.fittedCorimpSeq("past", 20);
  const MatrixF offline = model->imputeEpisodes(walk.gappy, walk.mask, walk.state, Episodes{});
  LiveRepair repair(std::move(model), 3, 2);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const std::vector<double> values = walk.values(i);
    repair.context() = walk.state.row(i);
    repair.repair(values, walk.observed(i));
    ASSERT_FALSE(repair.fallback()) << "tick " << i;
    EXPECT_FLOAT_EQ(static_cast<float>(repair.effort()[1]), offline(i, 1)) << "tick " << i;
    if (walk.mask(i, 0)) {
      EXPECT_EQ(repair.effort()[0], values[0]);
    }
  }
}

TEST(LiveRepair, AnImputerThatNeedsTheFutureIsRefusedWithWhatToDo) {
  MatrixF actions = MatrixF::Random(64, 2);
  ActionMask mask = ActionMask::Ones(64, 2);
  mask(3, 1) = 0;
  for (const char* method : {"interpolate", "corimp_seq"}) {  // corimp_seq fitted offline (time view both)
    ImputerSettings settings;
    settings.max_epochs = 1;
    settings.context_hidden = 8;
    auto model = makeImputer(method, settings);
    model->fit(actions, mask, MatrixF(64, 0));
    try {
      LiveRepair repair(std::move(model), 2);
      ADD_FAILURE() << method << " was taken for a live repair";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("neighbours in time"), std::string::npos) << e.what();
    }
  }
}

TEST(ChannelBuffer, StatesFollowTheStalenessRule) {
  ChannelBuffer buffer(3, nanoseconds(0.01));
  const TimeNs t0 = nanoseconds(100.0);
  buffer.take(t0);
  EXPECT_EQ(buffer.state(0), ChannelState::NeverReceived);
  EXPECT_EQ(buffer.update(0, 1.5, t0), Arrival::Step);
  buffer.update(1, std::numeric_limits<double>::quiet_NaN(), t0);
  buffer.markAbsent(2, t0);
  EXPECT_TRUE(buffer.ready(0) && buffer.ready(1) && !buffer.ready(2));
  // taken from the queue: fresh however old (the node waited for it)
  buffer.take(t0 + nanoseconds(0.5));
  EXPECT_EQ(buffer.state(0), ChannelState::Fresh);
  EXPECT_EQ(buffer.value(0), 1.5);
  EXPECT_EQ(buffer.state(1), ChannelState::NonFinite);
  EXPECT_EQ(buffer.state(2), ChannelState::Absent);
  EXPECT_FALSE(buffer.ready(0));
  // nothing taken: fresh for stale_after
  buffer.take(t0 + nanoseconds(0.01));
  EXPECT_EQ(buffer.state(0), ChannelState::Fresh);
  buffer.take(t0 + nanoseconds(0.0101));
  EXPECT_EQ(buffer.state(0), ChannelState::Stale);
  EXPECT_TRUE(buffer.receivedWithin(0, t0 + nanoseconds(0.02), nanoseconds(0.03)));
  buffer.update(2, -0.5, t0 + nanoseconds(0.005));
  buffer.take(t0 + nanoseconds(0.01));
  EXPECT_EQ(buffer.state(2), ChannelState::Fresh);
  EXPECT_EQ(buffer.value(2), -0.5);
}

TEST(ChannelBuffer, TwoStepsThatArriveTogetherAreTwoTicks) {
  // roscpp hands each topic's queue over in socket order: both steps of channel 0, then both of channel 1
  ChannelBuffer buffer(2, nanoseconds(0.01), 4);
  const TimeNs t0 = nanoseconds(100.0);
  buffer.update(0, 1.0, t0);
  buffer.update(0, 2.0, t0);
  EXPECT_FALSE(buffer.ready(1));
  buffer.update(1, 10.0, t0);
  ASSERT_TRUE(buffer.ready(0) && buffer.ready(1));
  buffer.take(t0);
  EXPECT_EQ(buffer.value(0), 1.0);
  EXPECT_EQ(buffer.value(1), 10.0);
  EXPECT_TRUE(buffer.ready(0) && !buffer.ready(1)) << "step 2 of channel 0 waits for channel 1's";
  EXPECT_FALSE(buffer.storming(0)) << "its second message is queued, no storm";
  EXPECT_TRUE(buffer.anyQueued());
  EXPECT_EQ(buffer.update(1, 20.0, t0), Arrival::Step);
  buffer.take(t0);
  EXPECT_EQ(buffer.value(0), 2.0);
  EXPECT_EQ(buffer.value(1), 20.0);
  EXPECT_FALSE(buffer.anyQueued());
  // A full queue drops its oldest value.
  for (int k = 0; k < 6; ++k) buffer.update(0, 30.0 + k, t0);
  EXPECT_EQ(buffer.overflows(0), 2u);
  buffer.take(t0);
  EXPECT_EQ(buffer.value(0), 32.0);
}

TEST(ChannelBuffer, CopiesStormsAndLateValues) {
  ChannelBuffer buffer(2, nanoseconds(0.01), 4, nanoseconds(0.0025));
  const TimeNs t0 = nanoseconds(100.0);
  buffer.update(0, 1.0, t0);
  buffer.update(1, 5.0, t0);
  buffer.take(t0);
  // A constant command: its repeat is ready but queues nothing; NaN repeated is a copy too.
  EXPECT_EQ(buffer.update(0, 1.0, t0 + nanoseconds(0.01)), Arrival::Copy);
  EXPECT_TRUE(buffer.ready(0));
  EXPECT_FALSE(buffer.anyQueued());
  buffer.update(1, 6.0, t0 + nanoseconds(0.01));
  buffer.take(t0 + nanoseconds(0.05));
  EXPECT_EQ(buffer.state(0), ChannelState::Fresh) << "a copy since the last tick counts as its value";
  EXPECT_EQ(buffer.value(0), 1.0);
  // A storm: channel 0 repeats itself three times in a step; then it is always ready (its messages neither
  // begin nor complete a step), and of its values only the newest counts.
  for (int k = 0; k < 3; ++k) buffer.update(0, 1.0, t0 + nanoseconds(0.02));
  buffer.update(1, 7.0, t0 + nanoseconds(0.02));
  buffer.take(t0 + nanoseconds(0.02));
  EXPECT_TRUE(buffer.storming(0));
  EXPECT_FALSE(buffer.storming(1));
  EXPECT_TRUE(buffer.ready(0));
  EXPECT_EQ(buffer.update(0, 1.0, t0 + nanoseconds(0.03)), Arrival::Copy);
  buffer.update(0, 2.0, t0 + nanoseconds(0.03));
  buffer.update(0, 3.0, t0 + nanoseconds(0.03));
  buffer.update(1, 8.0, t0 + nanoseconds(0.03));
  buffer.take(t0 + nanoseconds(0.03));
  EXPECT_EQ(buffer.value(0), 3.0);
  EXPECT_FALSE(buffer.anyQueued());
  buffer.update(0, 4.0, t0 + nanoseconds(0.04));
  buffer.update(1, 9.0, t0 + nanoseconds(0.04));
  buffer.take(t0 + nanoseconds(0.04));
  EXPECT_FALSE(buffer.storming(0)) << "one message a step again";
  // Channel 1 misses a tick (max_wait); its value for it arrives after the tick, before the next step begins:
  // late, so it is not queued (else channel 1 would lag a step behind from then on).
  buffer.update(0, 5.0, t0 + nanoseconds(0.05));
  buffer.take(t0 + nanoseconds(0.0525), true);
  EXPECT_EQ(buffer.state(1), ChannelState::Stale);
  EXPECT_EQ(buffer.update(1, 10.0, t0 + nanoseconds(0.053)), Arrival::Late);
  EXPECT_FALSE(buffer.ready(1));
  buffer.update(0, 6.0, t0 + nanoseconds(0.06));
  EXPECT_EQ(buffer.update(1, 11.0, t0 + nanoseconds(0.06)), Arrival::Step);
  buffer.take(t0 + nanoseconds(0.06));
  EXPECT_EQ(buffer.value(0), 6.0);
  EXPECT_EQ(buffer.value(1), 11.0) << "in step with channel 0";
  EXPECT_FALSE(buffer.anyQueued());
  // Later than lateWithin, it is queued, and counts for the next step: channel 1 gives 12 for channel 0's 13,
  // and 14 stays queued. At the next step, channel 1 holds more than channel 0, the oldest over stale_after
  // old: it lags, and 14 goes.
  buffer.update(0, 7.0, t0 + nanoseconds(0.07));
  buffer.take(t0 + nanoseconds(0.0725), true);
  EXPECT_EQ(buffer.update(1, 12.0, t0 + nanoseconds(0.076)), Arrival::Step);
  buffer.update(0, 13.0, t0 + nanoseconds(0.08));
  buffer.take(t0 + nanoseconds(0.08));
  EXPECT_EQ(buffer.value(1), 12.0);
  buffer.update(1, 14.0, t0 + nanoseconds(0.081));
  buffer.update(0, 15.0, t0 + nanoseconds(0.09));
  buffer.update(1, 16.0, t0 + nanoseconds(0.09));
  buffer.take(t0 + nanoseconds(0.092));
  EXPECT_EQ(buffer.lagDrops(1), 1u);
  EXPECT_EQ(buffer.value(0), 15.0);
  EXPECT_EQ(buffer.value(1), 16.0) << "in step again";
  EXPECT_FALSE(buffer.anyQueued());
}

TEST(ChannelBuffer, AClockThatWentBack) {
  ChannelBuffer buffer(2, nanoseconds(0.01));
  const TimeNs t0 = nanoseconds(100.0);
  buffer.update(1, 0.3, t0);
  buffer.take(t0);
  // The clock goes back 50 s: channel 1 (received "in the future") would look fresh for 50 s.
  const TimeNs back = t0 - nanoseconds(50.0);
  buffer.take(back);
  EXPECT_EQ(buffer.state(1), ChannelState::Fresh);
  buffer.clockWentBack(back);
  buffer.take(back);
  EXPECT_EQ(buffer.state(1), ChannelState::Stale) << "not fresh until it sends again";
  EXPECT_TRUE(buffer.receivedWithin(1, back, nanoseconds(0.03))) << "but still waited for";
  EXPECT_FALSE(buffer.receivedWithin(1, back + nanoseconds(0.03), nanoseconds(0.03))) << "for wait_window only";
  buffer.update(1, 0.5, back);
  buffer.take(back);
  EXPECT_EQ(buffer.state(1), ChannelState::Fresh);
}

TEST(RepairEvents, StampOrder) {
  const TimeNs t = nanoseconds(100.0);
  EXPECT_EQ(stampOrder(t, 0), StampOrder::InOrder);
  EXPECT_EQ(stampOrder(0, t), StampOrder::InOrder) << "unstamped";
  EXPECT_EQ(stampOrder(t + 1, t), StampOrder::InOrder);
  EXPECT_EQ(stampOrder(t, t), StampOrder::Duplicate);
  EXPECT_EQ(stampOrder(t - nanoseconds(0.02), t), StampOrder::OutOfOrder);
  EXPECT_EQ(stampOrder(t - nanoseconds(4.0), t), StampOrder::ClockJump);
}

TEST(RepairEvents, ThePeriodInOneLineAllocationFree) {
  const std::vector<std::string> joints = {"a", "b", "c"};
  RepairEvents events(3);
  const std::vector<ChannelState> fresh(3, ChannelState::Fresh);
  const std::vector<ChannelState> broken = {ChannelState::Stale, ChannelState::NonFinite, ChannelState::Fresh};
  bool warn = true;
  events.tick(fresh, false, nanoseconds(0.0005));
  EXPECT_EQ(events.describe(joints, "joint_states", nanoseconds(0.003), warn), "all channels observed");
  EXPECT_FALSE(warn);
  events.contextMessage(StampOrder::Duplicate);
  EXPECT_EQ(events.describe(joints, "joint_states", nanoseconds(0.003), warn),
            "all channels observed; context duplicate stamps: 1");
  EXPECT_FALSE(warn) << "a sim clock coarser than the rate stamps states alike";

  const long allocations = test::allocationsDuring([&] {
    for (int i = 0; i < 10; ++i) {
      events.tick(broken, i >= 8, nanoseconds(0.01));
      events.repaired(i == 3 ? kHighStd : 0);
      for (int m = 0; m < 10; ++m) events.message(2);
      events.contextMessage(StampOrder::OutOfOrder);
    }
    events.clockJumpedBack(nanoseconds(4.0));
  });
  EXPECT_EQ(allocations, 0);
  const std::string line = events.describe(joints, "joint_states", nanoseconds(0.003), warn);
  EXPECT_TRUE(warn);
  for (const char* part :
       {"clock jumped back 4 s", "stale: a (10 of 11 ticks)", "NaN/inf: b (10 of 11 ticks)",
        "2 of 11 ticks without input", "storm: c 9.1 msgs/tick", "context stale 0.01 s",
        "context out of order: 10 ignored", "fallback: standard deviation above max_std (1 of 11 ticks)"})
    EXPECT_NE(line.find(part), std::string::npos) << part << " not in: " << line;
  EXPECT_NEAR(events.messagesPerTick(2), 100.0 / 11.0, 1e-12);
  events.reset();
  events.tick(fresh, false, -1);
  EXPECT_EQ(events.describe(joints, "joint_states", nanoseconds(0.003), warn), "context never received (1 of 1 ticks)");
  EXPECT_EQ(events.describe(joints, "", nanoseconds(0.003), warn), "all channels observed") << "no context topic";
}

TEST(MaskStream, StepsAreTheRowsOfTheOfflineMask) {
  for (MissingPattern pattern : {MissingPattern::Block, MissingPattern::Entry, MissingPattern::Burst}) {
    MissingSpec spec;
    spec.pattern = pattern;
    spec.dim_list = {1, 4};
    spec.rate = 0.3;
    spec.mean_burst = 5.0;
    spec.seed = 11;
    const ActionMask offline = generateMask(spec, 500, 6);
    const MaskStream stream(spec, 6, 500);
    for (Eigen::Index k = 0; k < 1000; ++k)  // past the horizon it repeats
      for (int j = 0; j < 6; ++j) ASSERT_EQ(stream.kept(k, j), offline(k % 500, j) != 0) << toString(pattern);
  }
}

}  // namespace
}  // namespace corimp
