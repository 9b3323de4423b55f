// The fault campaign's plan and scoring without ROS: the plan is the same for the same seed and holds what
// its config asks for; a step tag survives in a value; the report counts a perfect node as perfect and
// each kind of failure (a lost step, a seq gap, a NaN, no recovery, silent diagnostics) where it happened,
// on per-joint Float64 input and on group commands (which name some faults in other words).
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <set>

#include "corimp/metrics/fault_campaign_report.h"
#include "corimp/missing/step_tag.h"

namespace corimp {
namespace {

FaultPlanConfig plan(std::uint64_t seed, std::int64_t steps) {
  FaultPlanConfig config;
  config.seed = seed;
  config.steps = steps;
  config.channels = 6;
  for (const auto& choice : schedulableFaultKinds()) config.kinds.push_back(choice.second);
  return config;
}

TEST(FaultSchedule, SameSeedSamePlanAndEveryKindInALongOne) {
  const FaultSchedule a(plan(3, 200000)), b(plan(3, 200000)), c(plan(4, 200000));
  ASSERT_EQ(a.events().size(), b.events().size());
  std::set<FaultKind> kinds;
  std::int64_t lastEnd = a.config().warmup;
  for (std::size_t i = 0; i < a.events().size(); ++i) {
    const FaultEvent& e = a.events()[i];
    EXPECT_EQ(e.kind, b.events()[i].kind);
    EXPECT_EQ(e.begin, b.events()[i].begin);
    EXPECT_EQ(e.channels, b.events()[i].channels);
    EXPECT_GE(e.begin, lastEnd + (i ? a.config().min_gap : 0)) << "events overlap or leave no gap";
    EXPECT_LE(e.end, a.config().steps);
    lastEnd = e.end;
    kinds.insert(e.kind);
    const long hit = std::count(e.channels.begin(), e.channels.end(), 1);
    if (e.kind == FaultKind::DropMany) {
      EXPECT_GE(hit, 2);
    }
    if (e.kind == FaultKind::PublisherRestart) {
      EXPECT_EQ(hit, 0) << "a dead process drops everything anyway";
    } else {
      EXPECT_GE(hit, 1) << toString(e.kind);
    }
    if (e.kind == FaultKind::Storm && e.stormChannel >= 0) {
      EXPECT_FALSE(e.hits(e.stormChannel));
    }
    EXPECT_EQ(a.at(e.begin), &e);
    EXPECT_EQ(a.at(e.end - 1), &e);
    EXPECT_EQ(a.at(e.end), nullptr);
  }
  EXPECT_EQ(kinds.size(), schedulableFaultKinds().size());
  EXPECT_NE(a.events()[0].begin == c.events()[0].begin && a.events()[0].kind == c.events()[0].kind &&
                a.events()[1].begin == c.events()[1].begin,
            true)
      << "another seed, the same plan";
  EXPECT_EQ(a.at(0), nullptr);
}

TEST(FaultSchedule, BadPlansAreErrors) {
  FaultPlanConfig config = plan(0, 100);
  EXPECT_THROW(FaultSchedule{config}, Error) << "no room after the warm-up";
  config = plan(0, 10000);
  config.kinds = {FaultKind::ClockJump};
  EXPECT_THROW(FaultSchedule{config}, Error);
  config = plan(0, 10000);
  config.max_length = 1;
  EXPECT_THROW(FaultSchedule{config}, Error);
}

TEST(StepTag, SurvivesInTheValueAndBarelyMovesIt) {
  for (double value : {0.731, -0.25, 1.0, -1.0, 1e-3, 0.0}) {
    for (std::int64_t step : {0LL, 1LL, 999LL, 16777215LL}) {
      const double tagged = withStepTag(value, step);
      EXPECT_EQ(stepTagOf(tagged), step);
      EXPECT_TRUE(std::isfinite(tagged));
      EXPECT_LE(std::abs(tagged - value), 4e-9 * std::max(std::abs(value), 1e-300) + 1e-300);
      EXPECT_EQ(std::signbit(tagged), std::signbit(value));
    }
  }
}

/// A campaign of `steps` at 1 kHz where the node answers every step at once with every value right: the
/// observed ones tagged, the dropped ones repaired to the truth; OK statuses every 10 ms outside faults,
/// a WARN naming the fault inside (on group commands: a storm of copies only in the count of repeats).
struct PerfectNode {
  FaultSchedule schedule;
  MatrixF truth;
  CampaignRecord record;

  explicit PerfectNode(std::int64_t steps, ActionSource input = ActionSource::Float64Topics)
      : schedule(plan(1, steps)), truth(MatrixF::Random(500, 6)) {
    record.schedule = &schedule;
    record.truth = &truth;
    record.startNs = 1000000000;
    record.rate = 1000.0;
    record.input = input;
    std::uint32_t seq = 0;
    std::int64_t repeats = 0;
    for (std::int64_t s = 0; s < steps; ++s) {
      const FaultEvent* e = schedule.at(s);
      const std::int64_t sentNs = record.startNs + s * 1000000 + 100000;
      const bool dead = e && e->kind == FaultKind::PublisherRestart;
      CampaignOutput out;
      out.receivedNs = sentNs + 300000;
      out.seq = seq++;
      for (std::size_t j = 0; j < 6; ++j) {
        const double t = truth(s % truth.rows(), static_cast<Eigen::Index>(j));
        const bool observed = !dead && !(e && e->hits(j));
        out.tags.push_back(observed ? s : -1);
        out.effort.push_back(observed ? withStepTag(t, s) : t);
      }
      record.outputs.push_back(out);
      if (!dead)
        record.sent.push_back(
            {s, sentNs,
             static_cast<std::uint32_t>(6 - (e ? std::count(e->channels.begin(), e->channels.end(), 1) : 0))});
      if (s % 10 == 5) {
        const std::string word = e ? diagnosticsWord(e, input) : "";
        const bool copies = word == kRepeatedGroupCommands;
        CampaignStatus status{out.receivedNs, e ? 1 : 0,
                              e ? "something " + (copies ? "" : word) : "all channels observed"};
        if (input == ActionSource::Float64MultiArray) {
          repeats += copies ? 9 : 0;
          status.repeatedGroupCommands = repeats;
          status.badGroupCommands = 0;
        }
        record.statuses.push_back(status);
      }
    }
  }
};

TEST(FaultCampaignReport, APerfectNodeLosesNothingAndRecoversFromEverything) {
  PerfectNode node(60000);
  const std::vector<FaultRow> rows = reportFaultCampaign(node.record);
  ASSERT_EQ(rows.size(), 1 + schedulableFaultKinds().size());
  EXPECT_EQ(rows[0].kind, FaultKind::None);
  std::uint64_t injected = 0;
  for (const FaultRow& row : rows) {
    SCOPED_TRACE(toString(row.kind));
    injected += row.injected;
    EXPECT_EQ(row.lostSteps + row.lostInTransport + row.nonFinite + row.passThroughErrors + row.repeats + row.mixed +
                  row.falseDrops,
              0u);
    EXPECT_GT(row.outputs, 0u);
    EXPECT_NEAR(row.percentileUs(0.99), 300.0, 1e-6);
    EXPECT_NEAR(row.maxGapMs, 1.0, 1e-9);
    if (row.kind == FaultKind::None) continue;
    EXPECT_EQ(row.recovered, row.injected);
    EXPECT_EQ(row.explained, row.injected);
    EXPECT_EQ(row.rmseRepaired(), 0.0);
    EXPECT_GT(row.rmseZero(), 0.1);
    EXPECT_EQ(row.example.rfind("something ", 0), 0u);
  }
  EXPECT_EQ(injected, node.schedule.events().size());
  EXPECT_NE(faultTableMarkdown(rows).find("| drop_one |"), std::string::npos);
  EXPECT_NE(faultTableJson(rows).find("\"lost_steps\": 0"), std::string::npos);
}

TEST(FaultCampaignReport, APerfectNodeOnGroupCommandsIsNamedInItsOwnWords) {
  PerfectNode node(60000, ActionSource::Float64MultiArray);
  const FaultEvent* copies = nullptr;
  for (const FaultEvent& e : node.schedule.events())
    if (e.kind == FaultKind::Storm && e.stormChannel >= 0) copies = &e;
  ASSERT_NE(copies, nullptr) << "the plan has no storm of a command channel";
  EXPECT_STREQ(diagnosticsWord(copies, ActionSource::Float64MultiArray), kRepeatedGroupCommands);
  for (const FaultRow& row : reportFaultCampaign(node.record)) {
    SCOPED_TRACE(toString(row.kind));
    if (row.kind == FaultKind::None) continue;
    EXPECT_EQ(row.explained, row.injected);
    EXPECT_EQ(row.recovered, row.injected);
  }
  // the same statuses do not name the faults the words of the other input name: the words are the input's
  node.record.input = ActionSource::Float64Topics;
  for (const FaultRow& row : reportFaultCampaign(node.record)) {
    SCOPED_TRACE(toString(row.kind));
    if (row.kind == FaultKind::DropOne || row.kind == FaultKind::DropMany || row.kind == FaultKind::Storm) {
      EXPECT_LT(row.explained, row.injected);
    }
  }
}

TEST(FaultCampaignReport, AStormOfGroupCommandsIsNamedByTheRepeatsAlone) {
  PerfectNode node(60000, ActionSource::Float64MultiArray);
  // every status says "storm", but the count of repeated group commands no longer grows
  for (CampaignStatus& status : node.record.statuses) {
    status.message += " storm";
    status.repeatedGroupCommands = 0;
  }
  std::uint64_t copyStorms = 0;
  for (const FaultEvent& e : node.schedule.events()) copyStorms += e.kind == FaultKind::Storm && e.stormChannel >= 0;
  ASSERT_GT(copyStorms, 0u);
  for (const FaultRow& row : reportFaultCampaign(node.record)) {
    if (row.kind != FaultKind::Storm) continue;
    EXPECT_EQ(row.explained, row.injected - copyStorms) << "a joint_states storm is named by the message";
  }
}

TEST(FaultCampaignReport, EachFailureCountsWhereItHappened) {
  PerfectNode node(60000);
  // the first drop_one: its first sent step never comes out, an output after it is a seq gap, one a NaN
  const FaultEvent* drop = nullptr;
  std::int64_t nextBegin = 0;
  for (const FaultEvent& e : node.schedule.events()) {
    if (drop && !nextBegin) nextBegin = e.begin;
    if (!drop && e.kind == FaultKind::DropOne) drop = &e;
  }
  ASSERT_NE(drop, nullptr);
  ASSERT_GT(nextBegin, 0);
  auto& outputs = node.record.outputs;
  outputs.erase(outputs.begin() + drop->begin);  // outputs[s] answered step s
  outputs[drop->begin + 5].effort[0] = std::nan("");
  // the statuses after it do not go back to OK before the next fault (so it did not recover) nor name it
  for (CampaignStatus& status : node.record.statuses) {
    const std::int64_t step = (status.receivedNs - node.record.startNs) / 1000000;
    if (step >= drop->begin && step < nextBegin) {
      status.level = 1;
      status.message = "something else";
    }
  }
  const std::vector<FaultRow> rows = reportFaultCampaign(node.record);
  for (const FaultRow& row : rows) {
    SCOPED_TRACE(toString(row.kind));
    const bool hit = row.kind == FaultKind::DropOne;
    EXPECT_EQ(row.lostSteps, hit ? 1u : 0u);
    EXPECT_EQ(row.lostInTransport, hit ? 1u : 0u);
    EXPECT_EQ(row.nonFinite, hit ? 1u : 0u);
    if (row.kind == FaultKind::None) continue;
    EXPECT_EQ(row.recovered, row.injected - (hit ? 1 : 0));
    EXPECT_EQ(row.explained, row.injected - (hit ? 1 : 0));
    if (hit) {
      EXPECT_NEAR(row.maxGapMs, 2.0, 1e-9);
    }
  }
}

TEST(FaultCampaignReport, StepsLostToALateSenderOrAStalledNodeAreCountedApart) {
  PerfectNode node(6000);
  const std::int64_t merged = 200, stalled = 500;  // in the warm-up: no fault
  auto& outputs = node.record.outputs;
  auto& sent = node.record.sent;
  // the sender, late, sends step 200 10 us before step 201; the node sees one step
  sent[merged].sentNs = sent[merged + 1].sentNs - 10000;
  // the node publishes nothing for 4 ms: steps 500-502 are never answered
  outputs.erase(outputs.begin() + stalled, outputs.begin() + stalled + 3);
  outputs.erase(outputs.begin() + merged);
  for (std::size_t i = 0; i < outputs.size(); ++i) outputs[i].seq = static_cast<std::uint32_t>(i);
  const FaultRow& none = reportFaultCampaign(node.record)[0];
  EXPECT_EQ(none.mergedSteps, 1u);
  EXPECT_EQ(none.stalledSteps, 3u);
  EXPECT_EQ(none.lostSteps, 0u);
  EXPECT_EQ(none.lostInTransport, 0u);
  // a group command is its whole step: two close together are two steps to the node, and one not answered is lost
  node.record.input = ActionSource::Float64MultiArray;
  const FaultRow& array = reportFaultCampaign(node.record)[0];
  EXPECT_EQ(array.mergedSteps, 0u);
  EXPECT_EQ(array.lostSteps, 1u);
  EXPECT_EQ(array.stalledSteps, 3u);
}

TEST(FaultCampaignReport, ClockJumpsHaveTheirOwnRow) {
  PerfectNode node(30000);
  // the third jump's window (clock_jump_window, 300 steps) would end after the campaign's: not scored
  node.record.clockJumpsNs = {node.record.startNs + 5000000000LL, node.record.startNs + 9000000000LL,
                              node.record.startNs + 29800000000LL};
  node.record.statuses.push_back({node.record.startNs + 5050000000LL, 1, "clock jumped back 4 s"});
  const std::vector<FaultRow> rows = reportFaultCampaign(node.record);
  ASSERT_EQ(rows.back().kind, FaultKind::ClockJump);
  EXPECT_EQ(rows.back().injected, 2u);
  EXPECT_EQ(rows.back().explained, 1u) << "only the first jump was named";
  EXPECT_EQ(rows.back().recovered, 2u);
  EXPECT_GT(rows.back().outputs, 500u);
}

TEST(FaultCampaignReport, AFaultTheDriverNeverSentIsNotScored) {
  PerfectNode node(60000);
  // the driver stalled over a whole storm: none of its steps went out, and no status could name it
  const auto& events = node.schedule.events();
  const auto storm =
      std::find_if(events.begin(), events.end(), [](const FaultEvent& e) { return e.kind == FaultKind::Storm; });
  ASSERT_NE(storm, events.end());
  const auto inStorm = [&](std::int64_t step) { return step >= storm->begin && step < storm->end + 100; };
  auto& sent = node.record.sent;
  sent.erase(std::remove_if(sent.begin(), sent.end(), [&](const CampaignSentStep& s) { return inStorm(s.step); }),
             sent.end());
  auto& statuses = node.record.statuses;
  const std::int64_t fromNs = node.record.startNs + storm->begin * 1000000,
                     toNs = fromNs + (storm->end - storm->begin + 100) * 1000000;
  statuses.erase(std::remove_if(statuses.begin(), statuses.end(),
                                [&](const CampaignStatus& s) { return s.receivedNs >= fromNs && s.receivedNs < toNs; }),
                 statuses.end());
  const std::vector<FaultRow> rows = reportFaultCampaign(node.record);
  const auto row = std::find_if(rows.begin(), rows.end(), [](const FaultRow& r) { return r.kind == FaultKind::Storm; });
  ASSERT_NE(row, rows.end());
  const auto storms = static_cast<std::uint64_t>(
      std::count_if(events.begin(), events.end(), [](const FaultEvent& e) { return e.kind == FaultKind::Storm; }));
  EXPECT_EQ(row->unsent, 1u);
  EXPECT_EQ(row->injected, storms - 1);
  EXPECT_EQ(row->explained, row->injected) << "the unsent storm counted as one /diagnostics missed";
  EXPECT_EQ(row->recovered, row->injected);
}

}  // namespace
}  // namespace corimp
