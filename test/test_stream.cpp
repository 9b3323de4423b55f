// The converter's ROS-free stages on hand-made streams (no bag, no roscpp): the resampler's grid, hold and
// staleness, a required channel's gap ending a segment; the transition assembler's rows, episode ends and
// whole-episode filter; the channel layout of a config; JointState name lookup.
#include <gtest/gtest.h>

#include <cmath>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/converter_layout.h"
#include "corimp/stream/joint_index.h"
#include "corimp/stream/resampler.h"
#include "corimp/stream/transition_assembler.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

constexpr TimeNs kMs = 1'000'000;

/// \brief Records what a Resampler emits.
struct RecordingSink : SampleSink {
  std::vector<GridSample> samples;
  std::vector<std::pair<bool, bool>> ends;  ///< (terminal, episode_end) per closed segment
  void sample(const GridSample& s) override { samples.push_back(s); }
  void endSegment(bool terminal, bool episode_end) override { ends.emplace_back(terminal, episode_end); }
};

ResamplerSettings tenMsGrid() {
  ResamplerSettings settings;
  settings.period = 10 * kMs;
  settings.stale_after = 15 * kMs;
  settings.gap = 25 * kMs;
  return settings;
}

TEST(Resampler, HoldsTheLastValueAndMasksAStaleOptionalChannel) {
  Resampler resampler(tenMsGrid(), {ChannelRole::Required, ChannelRole::Optional});
  RecordingSink sink;
  for (int k = 0; k <= 5; ++k) resampler.push(0, k * 10 * kMs, k);  // observation every 10 ms from t = 0
  resampler.push(1, 2 * kMs, 7.0);                                  // one action, then silence
  resampler.finish(sink);
  ASSERT_EQ(sink.samples.size(), 6u);
  for (int k = 0; k <= 5; ++k) {
    EXPECT_EQ(sink.samples[k].time, k * 10 * kMs);
    EXPECT_EQ(sink.samples[k].values[0], k);
  }
  EXPECT_FALSE(sink.samples[0].valid[1]) << "nothing before 2 ms";
  EXPECT_TRUE(sink.samples[1].valid[1]);  // 8 ms old
  EXPECT_EQ(sink.samples[1].values[1], 7.0);
  EXPECT_FALSE(sink.samples[2].valid[1]) << "18 ms old is stale";
  EXPECT_EQ(sink.samples[2].values[1], 0.0) << "a missing value is written as 0";
  EXPECT_EQ(resampler.missingSamples(1), 5);
  ASSERT_EQ(sink.ends.size(), 1u);
  EXPECT_EQ(sink.ends[0], std::make_pair(false, false)) << "the data's end cuts the segment";
}

TEST(Resampler, AGapInARequiredChannelEndsTheSegmentAndDropsItsSamples) {
  Resampler resampler(tenMsGrid(), {ChannelRole::Required});
  RecordingSink sink;
  for (TimeNs t : {0, 10, 20, 80, 90}) resampler.push(0, t * kMs, 1.0);
  resampler.finish(sink);
  // 0 to 40 ms (the 20 ms value held for up to `gap`), then nothing fresh until 80 ms
  ASSERT_EQ(sink.samples.size(), 7u);
  EXPECT_EQ(sink.samples[4].time, 40 * kMs);
  EXPECT_EQ(sink.samples[5].time, 80 * kMs);
  EXPECT_EQ(resampler.droppedSamples(), 3);  // 50, 60, 70
  EXPECT_EQ(sink.ends.size(), 2u);
}

TEST(Resampler, AnEpisodeEndClosesTheSegmentAsTerminal) {
  Resampler resampler(tenMsGrid(), {ChannelRole::Required});
  RecordingSink sink;
  for (int k = 0; k <= 3; ++k) resampler.push(0, k * 10 * kMs, k);
  resampler.endEpisode(25 * kMs, /*terminal=*/true);
  for (int k = 4; k <= 6; ++k) resampler.push(0, k * 10 * kMs, k);
  resampler.finish(sink);
  ASSERT_GE(sink.ends.size(), 2u);
  EXPECT_EQ(sink.ends[0], std::make_pair(true, true));
  EXPECT_EQ(sink.samples[2].time, 20 * kMs);
  EXPECT_EQ(sink.samples[3].time, 30 * kMs) << "the next episode starts after the end";
}

ConverterConfig twoJointConfig(const std::string& extra = "") {
  return parseConverterConfig("joints: [root, hip]\nrate: 100\nobservations: {exclude_positions: [root]}\n" + extra,
                              "test config");
}

TEST(ConverterLayout, ObservationsArePositionsLessExcludedThenVelocities) {
  const ChannelLayout layout = converterLayout(twoJointConfig());
  ASSERT_EQ(layout.roles.size(), 6u);  // 2 positions, 2 velocities, 2 actions
  EXPECT_EQ(layout.observation, (std::vector<int>{layout.position[1], layout.velocity[0], layout.velocity[1]}));
  EXPECT_EQ(layout.names[layout.action[1]], "effort:hip");
  EXPECT_EQ(layout.roles[layout.action[0]], ChannelRole::Optional);
  EXPECT_EQ(resamplerSettings(twoJointConfig()).period, 10 * kMs);
}

/// A grid sample of the two-joint layout: positions (x, 0), velocities (v, 0), actions (a0 observed, a1 missing).
GridSample sampleAt(const ChannelLayout& layout, TimeNs time, double x, double v, double a0) {
  GridSample s;
  s.time = time;
  s.values.assign(layout.roles.size(), 0.0);
  s.valid.assign(layout.roles.size(), 1);
  s.values[layout.position[0]] = x;
  s.values[layout.velocity[0]] = v;
  s.values[layout.action[0]] = a0;
  s.valid[layout.action[1]] = 0;
  return s;
}

TEST(TransitionAssembler, RowsPairConsecutiveSamplesAndTheSegmentEndMarksTheLast) {
  const ConverterConfig config = twoJointConfig();
  const ChannelLayout layout = converterLayout(config);
  const std::string path = test::scratchDir("stream_assembler") + "/rows.hdf5";
  {
    DatasetWriter writer(path, 3, 2, {}, 2, 2);
    // the reward hook sees the row's samples and its masked actions
    TransitionAssembler assembler(
        config, layout, writer,
        [&](const GridSample& before, const GridSample& after, const float* actions, const std::uint8_t* mask) {
          return after.values[layout.position[0]] - before.values[layout.position[0]] + (mask[1] ? 100.0 : actions[0]);
        });
    for (int k = 0; k < 3; ++k) assembler.sample(sampleAt(layout, k * 10 * kMs, k, 0.5 * k, 0.1 * k));
    assembler.endSegment(/*terminal=*/true, /*episode_end=*/true);
    assembler.flush();
    EXPECT_EQ(assembler.rows(), 2);
    EXPECT_EQ(assembler.episodes(), 1);
    EXPECT_EQ(assembler.staleEntries(), (std::vector<std::int64_t>{0, 2}));
    writer.finish({});
  }
  const Transitions t = readDataset(path);
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.observations(1, 1), 0.5f);       // velocity of root at sample 1
  EXPECT_EQ(t.next_observations(1, 1), 1.0f);  // ... and at sample 2
  EXPECT_EQ(t.qpos(1, 0), 1.0f) << "qpos keeps the excluded root position";
  EXPECT_EQ(t.actions(1, 0), 0.1f);
  EXPECT_EQ(t.action_mask(1, 1), 0);
  EXPECT_FLOAT_EQ(t.rewards[1], 1.0f + 0.1f);
  EXPECT_EQ(t.terminals.cast<int>().sum(), 1);
  EXPECT_EQ(t.terminals[1], 1);
  EXPECT_EQ(t.timeouts.cast<int>().sum(), 0);
}

TEST(TransitionAssembler, WholeOnlyLeavesOutASegmentThatDidNotEndInAnEpisodeEnd) {
  const ConverterConfig config = twoJointConfig("episodes: {end_topic: /done, whole_only: true}\n");
  const ChannelLayout layout = converterLayout(config);
  const std::string path = test::scratchDir("stream_whole") + "/rows.hdf5";
  DatasetWriter writer(path, 3, 2, {}, 2, 2);
  TransitionAssembler assembler(config, layout, writer);
  for (int k = 0; k < 4; ++k) assembler.sample(sampleAt(layout, k * 10 * kMs, k, 0.0, 0.0));
  assembler.endSegment(false, /*episode_end=*/false);  // a gap: not recorded whole
  assembler.flush();
  EXPECT_EQ(assembler.rows(), 0);
  EXPECT_EQ(assembler.discardedEpisodes(), 1);
  EXPECT_EQ(assembler.discardedRows(), 3);
}

TEST(JointIndex, FindsEachWantedJointAndFollowsANewNameList) {
  JointIndex index({"b", "x", "a"});
  EXPECT_EQ(index.of({"a", "b", "c"}), (std::vector<int>{1, -1, 0}));
  EXPECT_EQ(index.of({"x"}), (std::vector<int>{-1, 0, -1}));
  EXPECT_EQ(index.of({}), (std::vector<int>{-1, -1, -1}));
}

TEST(JointIndex, PicksEachWantedJointsEntryAndSaysWhichAMessageLacks) {
  JointIndex index({"b", "x", "a"});
  std::vector<double> picked(3, -1.0);
  std::vector<std::uint8_t> present(3, 9);
  // "a" is named but its field is short: a JointState may carry names without efforts
  index.pick({"x", "b", "a"}, {1.5, 2.5}, picked, present);
  EXPECT_EQ(picked, (std::vector<double>{2.5, 1.5, 0.0}));
  EXPECT_EQ(present, (std::vector<std::uint8_t>{1, 1, 0}));
  index.pick({"a"}, {NAN}, picked, present);  // NaN is the channel's to judge, not the message's
  EXPECT_EQ(present, (std::vector<std::uint8_t>{0, 0, 1}));
  EXPECT_TRUE(std::isnan(picked[2]));
  EXPECT_EQ(picked[0], 0.0);
}

TEST(JointIndex, ReadsANamelessMessageInOrderOnlyWhenAskedTo) {
  // a 6-DoF arm's driver publishes positions and efforts without names (../shared/data/real's ur6dof bag)
  JointIndex byName({"j0", "j1", "j2"}), byIndex({"j0", "j1", "j2"}, true);
  EXPECT_EQ(byName.of({}), (std::vector<int>{-1, -1, -1}));
  EXPECT_EQ(byIndex.of({}), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(byIndex.of({"j2", "j0"}), (std::vector<int>{1, -1, 0}));  // names, where a message has them, rule
  std::vector<double> picked(3);
  std::vector<std::uint8_t> present(3);
  byIndex.pick({}, {1.0, NAN}, picked, present);  // a short field: j2 absent; a NaN: the channel judges it
  EXPECT_EQ(present, (std::vector<std::uint8_t>{1, 1, 0}));
  EXPECT_EQ(picked[0], 1.0);
  EXPECT_TRUE(std::isnan(picked[1]));
}

}  // namespace
}  // namespace corimp
