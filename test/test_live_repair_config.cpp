// imputer_node's params without a master (LiveRepairConfig): the defaults that scale with the rate, the one line
// naming a bad param, and what the step rules and the repair's timing are made of them. And the two pieces the node
// feeds from messages: the context row (ContextRow) and the channel state changes it logs (ChannelStateChanges).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "corimp/data/error.h"
#include "corimp/stream/channel_state_changes.h"
#include "corimp/stream/context_row.h"
#include "corimp/stream/live_repair_config.h"

namespace corimp {
namespace {

LiveRepairConfig threeJoints() {
  LiveRepairConfig config;
  config.modelFile = "model.h5";
  config.joints = {"j0", "j1", "j2"};
  config.effortTopics = {"j0/command", "j1/command", "j2/command"};
  return config;
}

/// the message check() refuses `config` with after `change` ("" if it accepts)
std::string refusal(const std::function<void(LiveRepairConfig&)>& change) {
  LiveRepairConfig config = threeJoints();
  change(config);
  try {
    config.check();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(LiveRepairConfig, TimingDefaultsScaleWithTheRate) {
  LiveRepairConfig config = threeJoints();
  config.rate = 1000.0;
  config.check();
  EXPECT_DOUBLE_EQ(config.staleAfter, 0.5e-3);
  EXPECT_DOUBLE_EQ(config.maxWait, 0.25e-3);
  EXPECT_DOUBLE_EQ(config.waitWindow, 3e-3);
  EXPECT_DOUBLE_EQ(config.maxContextAge, 3e-3);  // wait_window's
  EXPECT_EQ(config.modelId, "model.h5");
  EXPECT_EQ(config.outputCommandTopics,
            (std::vector<std::string>{"repaired/j0/command", "repaired/j1/command", "repaired/j2/command"}));
  EXPECT_EQ(config.contextJoints, config.joints);

  const StepRules rules = config.stepRules(7);
  EXPECT_EQ(rules.channels, 3u);
  EXPECT_EQ(rules.contextDim, 7u);
  EXPECT_EQ(rules.staleAfter, 500000);
  EXPECT_EQ(rules.maxWait, 250000);
  EXPECT_EQ(rules.waitWindow, 3000000);
  EXPECT_EQ(rules.queueSize, 4u);
  const StateContextRepair::Timing timing = config.repairTiming();
  EXPECT_EQ(timing.stateFreshFor, 500000);
  EXPECT_EQ(timing.lateStateWithin, 250000);
  EXPECT_EQ(timing.maxRowWait, 1500000);  // the watchdog's 1.5 periods
  EXPECT_EQ(timing.maxStateAge, 3000000);
  EXPECT_EQ(timing.staleFallback, StaleContextFallback::Zero);
}

TEST(LiveRepairConfig, ParamsSetKeepTheirValues) {
  LiveRepairConfig config = threeJoints();
  config.staleAfter = 0.02;
  config.maxWait = 0.0;
  config.waitWindow = 0.05;
  config.maxContextAge = 0.0;  // any age
  config.modelId = "gait v2";
  config.check();
  EXPECT_DOUBLE_EQ(config.staleAfter, 0.02);
  EXPECT_DOUBLE_EQ(config.maxWait, 0.0);
  EXPECT_DOUBLE_EQ(config.waitWindow, 0.05);
  EXPECT_DOUBLE_EQ(config.maxContextAge, 0.0);
  EXPECT_EQ(config.modelId, "gait v2");
}

TEST(LiveRepairConfig, ABadParamIsNamed) {
  EXPECT_EQ(refusal([](LiveRepairConfig&) {}), "");
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.modelFile.clear(); }).find("'model_file' is not set"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.joints.clear(); }).find("'joints' is empty"), std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) {
              c.effortTopics.pop_back();
            }).find("'effort_topics' has 2 topics, 'joints' has 3 names"),
            std::string::npos);
  // the other inputs need no per-joint topics, but their own
  EXPECT_EQ(refusal([](LiveRepairConfig& c) {
              c.input = ActionSource::Float64MultiArray;
              c.effortTopics.clear();
            }),
            "");
  EXPECT_NE(refusal([](LiveRepairConfig& c) {
              c.input = ActionSource::Float64MultiArray;
              c.effortArrayTopic.clear();
            }).find("'effort_array_topic' is empty"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) {
              c.input = ActionSource::JointStateEffort;
              c.effortStateTopic.clear();
            }).find("'effort_state_topic' is empty"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.outputArrayTopic.clear(); }).find("'output_array_topic' is empty"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) {
              c.outputCommandTopics = {"a", "b"};
            }).find("'output_command_topics' has 2 topics"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) {
              c.contextExcluded = {"base"};
            }).find("'context_exclude_positions' names 'base', which is not in 'context_joints' (j0,j1,j2)"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.contextVelocityClip = 0.0; }).find("'context_velocity_clip' is 0"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) {
              c.contextMode = ContextMode::Delayed;
            }).find("'context_mode' is 'delayed', which needs 'context_topic'"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.maxContextAge = -1.0; }).find("'max_context_age' is -1"),
            std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.stdGate.maxStd = -0.5; }).find("'max_std' is -0.5"), std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.rate = 0.0; }).find("'rate' is 0"), std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.queueSize = 0; }).find("queue_size (0)"), std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.maxWait = -0.001; }).find("max_wait (-0.001)"), std::string::npos);
  EXPECT_NE(refusal([](LiveRepairConfig& c) { c.staleAfter = 0.0; }).find("stale_after (0)"), std::string::npos);
}

TEST(LiveRepairConfig, TheContextComesFromTheEffortMessageOnlyOnItsOwnTopic) {
  LiveRepairConfig config = threeJoints();
  config.input = ActionSource::JointStateEffort;
  config.contextTopic = "joint_states";
  EXPECT_FALSE(config.contextFromEffortMessage());
  config.effortStateTopic = "joint_states";
  EXPECT_TRUE(config.contextFromEffortMessage());
  config.input = ActionSource::Float64Topics;
  EXPECT_FALSE(config.contextFromEffortMessage());
}

TEST(LiveRepairConfig, TheContextLayoutAndTheModelInputsComeFromTheParams) {
  LiveRepairConfig config = threeJoints();
  config.contextTopic = "joint_states";
  config.contextJoints = {"base", "j0", "j1", "j2"};
  config.contextExcluded = {"base"};
  config.contextVelocityClip = 10.0;
  config.contextMode = ContextMode::Delayed;
  config.check();
  const StateLayout layout = config.contextLayout();
  EXPECT_EQ(layout.width(), 7);
  EXPECT_TRUE(std::isinf(layout.velocity_clip));  // open until the model is read
  const LiveModelInputs inputs = config.modelInputs();
  EXPECT_EQ(inputs.modelFile, "model.h5");
  EXPECT_EQ(inputs.joints, config.joints);
  EXPECT_EQ(inputs.contextTopic, "joint_states");
  EXPECT_EQ(inputs.layout.columnNames(), layout.columnNames());
  EXPECT_EQ(inputs.velocityClip, 10.0);
  EXPECT_EQ(inputs.mode, ContextMode::Delayed);
}

TEST(LiveRepairConfig, EveryChoiceHasOneName) {
  for (const auto& [name, value] : contextModeParamChoices())
    EXPECT_EQ(choiceName(value, contextModeParamChoices()), name);
  for (const auto& [name, value] : staleContextFallbackChoices())
    EXPECT_EQ(choiceName(value, staleContextFallbackChoices()), name);
  for (const auto& [name, value] : highStdFallbackChoices())
    EXPECT_EQ(choiceName(value, highStdFallbackChoices()), name);
  EXPECT_EQ(std::string(toString(ContextMode::Causal)), "causal");
  EXPECT_EQ(std::string(toString(ContextMode::Delayed)), "delayed");
  EXPECT_EQ(choiceName(std::optional<ContextMode>(ContextMode::Delayed), contextModeParamChoices()),
            toString(ContextMode::Delayed));
}

TEST(ContextRow, EncodesTheLayoutAndKeepsWhatAMessageLacks) {
  // base's position left out, velocities clipped at 10: the converter's layout for a free root
  ContextRow row(makeStateLayout({"base", "j0", "j1"}, {"base"}, 10.0, "the test's"));
  ASSERT_EQ(row.width(), 5u);
  float out[5];
  row.write(out);
  for (const float value : out) EXPECT_EQ(value, 0.0f);  // 0 before any message

  row.take({"j1", "base", "j0"}, {1.1, 9.0, 0.5}, {-20.0, 3.0, 0.25});
  row.write(out);
  EXPECT_EQ(std::vector<float>(out, out + 5), (std::vector<float>{0.5f, 1.1f, 3.0f, 0.25f, -10.0f}));
  // j1 missing, j0's position NaN, no velocities: each keeps its last value
  row.take({"base", "j0"}, {2.0, NAN}, {});
  row.write(out);
  EXPECT_EQ(std::vector<float>(out, out + 5), (std::vector<float>{0.5f, 1.1f, 3.0f, 0.25f, -10.0f}));
  row.take({"base", "j0"}, {2.0, 0.75}, {4.0, NAN});
  row.write(out);
  EXPECT_EQ(std::vector<float>(out, out + 5), (std::vector<float>{0.75f, 1.1f, 4.0f, 0.25f, -10.0f}));
}

TEST(ContextRow, ReadsANamelessMessageInTheLayoutsOrderWhenAskedTo) {
  StateLayout positions = makeStateLayout({"j0", "j1"}, {}, 10.0, "the test's");
  positions.velocities = false;  // the ur6dof bag's /joint_state has none
  ContextRow byName(positions), byIndex(positions, true);
  ASSERT_EQ(byIndex.width(), 2u);
  float out[2];
  byName.take({}, {0.5, -0.25}, {});
  byName.write(out);
  EXPECT_EQ(std::vector<float>(out, out + 2), (std::vector<float>{0.0f, 0.0f}));
  byIndex.take({}, {0.5, -0.25}, {});
  byIndex.write(out);
  EXPECT_EQ(std::vector<float>(out, out + 2), (std::vector<float>{0.5f, -0.25f}));
}

TEST(ChannelStateChanges, ReportsEachChangeOnce) {
  const TimeNs ms = 1000000;
  ChannelBuffer buffer(3, 5 * ms);  // stale_after 5 ms
  ChannelStateChanges changes({"j0", "j1", "j2"});
  EXPECT_FALSE(changes.changed(buffer));  // never received: where every channel starts, and no line of its own

  buffer.update(0, 1.0, 10 * ms);
  buffer.update(1, NAN, 10 * ms);
  buffer.take(10 * ms, true);  // j2 never sent
  ASSERT_TRUE(changes.changed(buffer));
  ChannelStateChanges::Report report = changes.report(buffer);
  EXPECT_EQ(report.missing, std::vector<std::string>{"j1 (NaN/inf)"});
  EXPECT_EQ(report.recovered, std::vector<std::string>{"j0"});
  EXPECT_FALSE(changes.changed(buffer));  // reported once
  EXPECT_TRUE(changes.report(buffer).missing.empty());

  buffer.update(1, 2.0, 20 * ms);
  buffer.take(20 * ms, true);  // j0 silent for 10 ms: stale; j1 back
  report = changes.report(buffer);
  EXPECT_EQ(report.missing, std::vector<std::string>{"j0 (stale)"});
  EXPECT_EQ(report.recovered, std::vector<std::string>{"j1"});
}

}  // namespace
}  // namespace corimp
