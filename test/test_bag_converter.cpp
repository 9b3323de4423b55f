// Bags written here with the rosbag C++ API convert to hand-computed arrays: ZOH and linear
// resampling, header vs record time, stale and NaN commands masked, episode ends by topic, gap and
// length, several bags in time order (and bags recorded apart as episodes of their own), nameless
// JointStates by index, a grid phase, effort limits as action bounds, Gym rewards, sim_node's step outcomes
// with whole episodes only; and bad input fails with one clear message and leaves no file behind.
#include <corimp/StepOutcome.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/ros/bag_converter.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

namespace fs = std::filesystem;

/// seconds -> ros::Time without rounding surprises (tests use multiples of 10 ms)
ros::Time at(double seconds) {
  const auto ms = static_cast<std::int64_t>(std::llround(seconds * 1000.0));
  return ros::Time(static_cast<uint32_t>(ms / 1000), static_cast<uint32_t>(ms % 1000) * 1'000'000u);
}

sensor_msgs::JointState jointState(double stamp, std::vector<std::string> names, std::vector<double> position,
                                   std::vector<double> velocity, std::vector<double> effort = {}) {
  sensor_msgs::JointState state;
  state.header.stamp = at(stamp);
  state.name = std::move(names);
  state.position = std::move(position);
  state.velocity = std::move(velocity);
  state.effort = std::move(effort);
  return state;
}

std_msgs::Float64 float64(double value) {
  std_msgs::Float64 message;
  message.data = value;
  return message;
}

void writeBag(const std::string& path, const std::function<void(rosbag::Bag&)>& fill) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  fill(bag);
  bag.close();
}

/// Two joints a, b at 10 Hz; commands /a/command, /b/command.
const char* kBaseConfig = R"(
joints: [a, b]
rate: 10
stale_after: 0.15
)";

class BagConverterTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }

  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  Transitions convert(const std::string& yaml, const std::vector<std::string>& bags,
                      ConversionReport* report = nullptr) {
    BagConverter converter(parseConverterConfig(yaml, "test config"), bags);
    const ConversionReport done = converter.convert(path("out.hdf5"));
    if (report) *report = done;
    return readDataset(path("out.hdf5"));
  }

  /// The conversion fails with a message containing `fragment`, and leaves only the bags behind.
  void expectFailure(const std::string& yaml, const std::vector<std::string>& bags, const std::string& fragment) {
    fs::remove(path("out.hdf5"));  // a conversion that succeeded before this one
    try {
      BagConverter converter(parseConverterConfig(yaml, "test config"), bags);
      converter.convert(path("out.hdf5"));
      ADD_FAILURE() << "no error, expected one containing: " << fragment;
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(fragment), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    }
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_EQ(entry.path().extension(), ".bag") << "left behind: " << entry.path();
  }

  /// Joint states at irregular record times (= stamps), commands at 10 Hz; /b/command skips 1.1 and 1.2.
  std::string irregularBag(const std::string& name) {
    const std::string file = path(name);
    writeBag(file, [](rosbag::Bag& bag) {
      const double times[] = {1.00, 1.07, 1.18, 1.31};
      for (int i = 0; i < 4; ++i)
        bag.write("/joint_states", at(times[i]),
                  jointState(times[i], {"a", "b"}, {1.0 + i, 10.0 + i}, {0.5 * i, -1.0 * i}));
      for (int i = 0; i < 4; ++i) bag.write("/a/command", at(1.0 + 0.1 * i), float64(0.25 * (i + 1)));
      bag.write("/b/command", at(1.00), float64(-1.0));
      bag.write("/b/command", at(1.30), float64(-4.0));
    });
    return file;
  }

  std::string dir_;
};

TEST_F(BagConverterTest, ZeroOrderHoldTakesTheLastMessageAndMasksStaleCommands) {
  ConversionReport report;
  const Transitions t = convert(kBaseConfig, {irregularBag("irregular.bag")}, &report);
  // Samples at 1.0, 1.1, 1.2, 1.3 hold the joint states of 1.00, 1.07, 1.18, 1.18 -> 3 rows.
  ASSERT_EQ(t.rows(), 3);
  const int state_of_sample[] = {0, 1, 2, 2};
  for (int r = 0; r < 3; ++r) {
    for (int next = 0; next < 2; ++next) {
      const int i = state_of_sample[r + next];
      const MatrixF& obs = next ? t.next_observations : t.observations;
      EXPECT_EQ(obs(r, 0), 1.0f + i);
      EXPECT_EQ(obs(r, 1), 10.0f + i);
      EXPECT_EQ(obs(r, 2), 0.5f * i);
      EXPECT_EQ(obs(r, 3), -1.0f * i);
    }
    EXPECT_EQ(t.qpos(r, 0), 1.0f + state_of_sample[r]);
    EXPECT_EQ(t.qvel(r, 1), -1.0f * state_of_sample[r]);
    EXPECT_EQ(t.actions(r, 0), 0.25f * (r + 1));
    EXPECT_EQ(t.action_mask(r, 0), 1);
    EXPECT_EQ(t.rewards[r], 0.0f);
  }
  // /b/command of 1.00 is 0.1 s old at 1.1 (fresh), 0.2 s at 1.2 (stale: 0 and mask 0).
  EXPECT_EQ(t.actions(0, 1), -1.0f);
  EXPECT_EQ(t.actions(1, 1), -1.0f);
  EXPECT_EQ(t.actions(2, 1), 0.0f);
  EXPECT_EQ(t.action_mask(2, 1), 0);
  EXPECT_EQ(t.timeouts.cast<int>().sum(), 1);
  EXPECT_EQ(t.timeouts[2], 1);
  EXPECT_EQ(t.terminals.cast<int>().sum(), 0);
  EXPECT_EQ(report.stale_action_entries, 1);
  EXPECT_EQ(t.metadata.at("stale_action_entries"), "1");
  EXPECT_EQ(t.metadata.at("stale_action_entries_per_joint"), "0,1");
  EXPECT_EQ(t.metadata.at("bags"), "irregular.bag");
  EXPECT_EQ(t.metadata.at("interpolation"), "zoh");
  EXPECT_EQ(t.metadata.at("messages"), "10");
  EXPECT_EQ(t.metadata.at("messages_per_topic"), "/a/command:4,/b/command:2,/joint_states:4");
  EXPECT_NE(t.metadata.at("converter_config").find("stale_after: 0.15"), std::string::npos);
}

TEST_F(BagConverterTest, LinearInterpolatesBetweenNeighboursWithinStaleAfter) {
  const Transitions t = convert(std::string(kBaseConfig) + "interpolation: linear\n", {irregularBag("irregular.bag")});
  ASSERT_EQ(t.rows(), 3);
  // The converter's formula, in the same order of operations: last + (next - last) * dt / span (ns).
  const auto lerp = [](double last, double next, double dt, double span) {
    return static_cast<float>(last + (next - last) * dt / span);
  };
  // position a: 1 @1.00, 2 @1.07, 3 @1.18, 4 @1.31
  const float a[] = {1.0f, lerp(2, 3, 3e7, 1.1e8), lerp(3, 4, 2e7, 1.3e8)};
  EXPECT_EQ(t.observations(0, 0), a[0]);
  EXPECT_EQ(t.observations(1, 0), a[1]);
  EXPECT_EQ(t.observations(2, 0), a[2]);
  EXPECT_EQ(t.next_observations(2, 0), lerp(3, 4, 1.2e8, 1.3e8));
  // /b/command: 1.00 and 1.30 are 0.3 s apart (> stale_after): held at 1.1, missing at 1.2.
  EXPECT_EQ(t.actions(1, 1), -1.0f);
  EXPECT_EQ(t.action_mask(2, 1), 0);
}

TEST_F(BagConverterTest, HeaderStampsOrRecordTimesPlaceTheSamples) {
  const std::string file = path("delayed.bag");
  // Stamps every 0.1 s, delivered in a burst: record times 1.00, 1.15, 1.16, 1.30.
  writeBag(file, [](rosbag::Bag& bag) {
    const double record[] = {1.00, 1.15, 1.16, 1.30};
    for (int i = 0; i < 4; ++i)
      bag.write("/joint_states", at(record[i]), jointState(1.0 + 0.1 * i, {"a", "b"}, {double(i), 0}, {0, 0}));
    for (int i = 0; i < 4; ++i) {
      bag.write("/a/command", at(1.0 + 0.1 * i), float64(i));
      bag.write("/b/command", at(1.0 + 0.1 * i), float64(i));
    }
  });
  const Transitions header = convert(std::string(kBaseConfig) + "time_source: header\n", {file});
  ASSERT_EQ(header.rows(), 3);
  for (int r = 0; r < 3; ++r) EXPECT_EQ(header.observations(r, 0), float(r));
  EXPECT_EQ(header.next_observations(2, 0), 3.0f);

  const Transitions record = convert(std::string(kBaseConfig) + "time_source: record\n", {file});
  ASSERT_EQ(record.rows(), 3);
  // At 1.1 only the message recorded at 1.00 has arrived.
  const float expected[] = {0, 0, 2};
  for (int r = 0; r < 3; ++r) EXPECT_EQ(record.observations(r, 0), expected[r]);
  for (int r = 0; r < 3; ++r) EXPECT_EQ(record.actions(r, 0), float(r));
}

TEST_F(BagConverterTest, EpisodeEndTopicSplitsAndMarksTerminals) {
  const std::string file = path("episodes.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    for (int i = 0; i < 6; ++i) {
      const double t = 1.0 + 0.1 * i;
      bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {double(i), 0}, {0, 0}, {10.0 + i, 20.0 + i}));
    }
    std_msgs::Bool fell;
    fell.data = true;
    bag.write("/episode_end", at(1.25), fell);
  });
  const Transitions t =
      convert(std::string(kBaseConfig) + "actions: {source: joint_state_effort}\nepisodes: {end_topic: /episode_end}\n",
              {file});
  // Samples 1.0 1.1 1.2 | 1.3 1.4 1.5 -> rows (0,1) (1,2) terminal, (3,4) (4,5) timeout.
  ASSERT_EQ(t.rows(), 4);
  const float first[] = {0, 1, 3, 4};
  for (int r = 0; r < 4; ++r) {
    EXPECT_EQ(t.observations(r, 0), first[r]);
    EXPECT_EQ(t.next_observations(r, 0), first[r] + 1);
    EXPECT_EQ(t.actions(r, 0), 10.0f + first[r]);
    EXPECT_EQ(t.actions(r, 1), 20.0f + first[r]);
  }
  EXPECT_EQ(t.terminals.cast<int>(), (Eigen::Vector4i() << 0, 1, 0, 0).finished());
  EXPECT_EQ(t.timeouts.cast<int>(), (Eigen::Vector4i() << 0, 0, 0, 1).finished());
  EXPECT_EQ(t.metadata.at("episodes"), "2");
}

TEST_F(BagConverterTest, JointStateGapEndsTheEpisodeAndDropsTheSamplesInIt) {
  const std::string file = path("gap.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    for (double t : {1.0, 1.1, 1.2, 2.0, 2.1, 2.2}) {
      bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {t, 0}, {0, 0}));
      bag.write("/a/command", at(t), float64(t));
      bag.write("/b/command", at(t), float64(-t));
    }
  });
  ConversionReport report;
  const Transitions t = convert(std::string(kBaseConfig) + "episodes: {gap: 0.15}\n", {file}, &report);
  // 1.0 1.1 1.2 1.3 (held, 0.1 s old) | 1.4 .. 1.9 dropped | 2.0 2.1 2.2
  ASSERT_EQ(t.rows(), 5);
  const float first[] = {1.0f, 1.1f, 1.2f, 2.0f, 2.1f};
  for (int r = 0; r < 5; ++r) EXPECT_FLOAT_EQ(t.observations(r, 0), first[r]);
  EXPECT_FLOAT_EQ(t.next_observations(2, 0), 1.2f);  // sample 1.3 holds 1.2
  EXPECT_EQ(t.action_mask(2, 0), 1);                 // the command of 1.2, at sample 1.2
  EXPECT_EQ(t.timeouts.cast<int>(), (Eigen::Matrix<int, 5, 1>() << 0, 0, 1, 0, 1).finished());
  EXPECT_EQ(report.dropped_samples, 6);
}

TEST_F(BagConverterTest, FixedLengthMarksEveryLengthThRowAsTimeout) {
  const std::string file = path("long.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    for (int i = 0; i < 7; ++i) {
      const double t = 1.0 + 0.1 * i;
      bag.write("/joint_states", at(t), jointState(t, {"b", "a"}, {0, double(i)}, {0, 0}, {1, 2}));
    }
  });
  const Transitions t =
      convert(std::string(kBaseConfig) + "actions: {source: joint_state_effort}\nepisodes: {length: 2}\n", {file});
  ASSERT_EQ(t.rows(), 6);
  EXPECT_EQ(t.timeouts.cast<int>(), (Eigen::Matrix<int, 6, 1>() << 0, 1, 0, 1, 0, 1).finished());
  // joint order comes from the config, not from the message
  for (int r = 0; r < 6; ++r) EXPECT_EQ(t.observations(r, 0), float(r));
  EXPECT_EQ(t.actions(0, 0), 2.0f);
  EXPECT_EQ(t.actions(0, 1), 1.0f);
}

TEST_F(BagConverterTest, SeveralBagsAreMergedInTimeOrder) {
  const Transitions whole = convert(kBaseConfig, {irregularBag("whole.bag")});
  // the same messages split over two bags, passed in the wrong order
  const std::string early = path("early.bag"), late = path("late.bag");
  writeBag(early, [](rosbag::Bag& bag) {
    bag.write("/joint_states", at(1.00), jointState(1.00, {"a", "b"}, {1, 10}, {0, 0}));
    bag.write("/joint_states", at(1.18), jointState(1.18, {"a", "b"}, {3, 12}, {1, -2}));
    for (int i = 0; i < 2; ++i) bag.write("/a/command", at(1.0 + 0.1 * i), float64(0.25 * (i + 1)));
    bag.write("/b/command", at(1.00), float64(-1.0));
  });
  writeBag(late, [](rosbag::Bag& bag) {
    bag.write("/joint_states", at(1.07), jointState(1.07, {"a", "b"}, {2, 11}, {0.5, -1}));
    bag.write("/joint_states", at(1.31), jointState(1.31, {"a", "b"}, {4, 13}, {1.5, -3}));
    for (int i = 2; i < 4; ++i) bag.write("/a/command", at(1.0 + 0.1 * i), float64(0.25 * (i + 1)));
    bag.write("/b/command", at(1.30), float64(-4.0));
  });
  const Transitions merged = convert(kBaseConfig, {late, early});
  ASSERT_EQ(merged.rows(), whole.rows());
  EXPECT_EQ(merged.observations, whole.observations);
  EXPECT_EQ(merged.next_observations, whole.next_observations);
  EXPECT_EQ(merged.actions, whole.actions);
  EXPECT_EQ(merged.action_mask, whole.action_mask);
  EXPECT_EQ(merged.metadata.at("bags"), "late.bag,early.bag");
}

TEST_F(BagConverterTest, ChunkedCompressedAndOutOfOrderBagsConvertAlike) {
  const Transitions single_chunk = convert(kBaseConfig, {irregularBag("single.bag")});
  // The irregular bag's messages one chunk each: in time order with lz4 (streamed chunk by chunk),
  // in the written order, whose chunks overlap in time, and bz2-compressed (both read through
  // rosbag::View).
  struct Stamped {
    double time;
    std::string topic;
    double value;
  };
  std::vector<Stamped> messages;
  const double state_times[] = {1.00, 1.07, 1.18, 1.31};
  for (int i = 0; i < 4; ++i) messages.push_back({state_times[i], "/joint_states", double(i)});
  for (int i = 0; i < 4; ++i) messages.push_back({1.0 + 0.1 * i, "/a/command", 0.25 * (i + 1)});
  messages.push_back({1.00, "/b/command", -1.0});
  messages.push_back({1.30, "/b/command", -4.0});
  const auto write = [&](const std::string& name, rosbag::compression::CompressionType compression,
                         const std::vector<Stamped>& order) {
    writeBag(path(name), [&](rosbag::Bag& bag) {
      bag.setChunkThreshold(1);
      bag.setCompression(compression);
      for (const Stamped& m : order) {
        if (m.topic == "/joint_states") {
          const int i = int(m.value);
          bag.write(m.topic, at(m.time), jointState(m.time, {"a", "b"}, {1.0 + i, 10.0 + i}, {0.5 * i, -1.0 * i}));
        } else {
          bag.write(m.topic, at(m.time), float64(m.value));
        }
      }
    });
    return path(name);
  };
  std::vector<Stamped> sorted = messages;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Stamped& a, const Stamped& b) { return a.time < b.time; });
  const Transitions streamed = convert(kBaseConfig, {write("lz4_chunks.bag", rosbag::compression::LZ4, sorted)});
  EXPECT_EQ(streamed.metadata.at("bags_read_via_rosbag_view"), "none (all streamed chunk by chunk)");
  const Transitions via_view =
      convert(kBaseConfig, {write("overlapping.bag", rosbag::compression::Uncompressed, messages)});
  EXPECT_EQ(via_view.metadata.at("bags_read_via_rosbag_view"),
            "overlapping.bag (chunks overlap in time (written out of order))");
  const Transitions bz2 = convert(kBaseConfig, {write("bz2.bag", rosbag::compression::BZ2, sorted)});
  EXPECT_EQ(bz2.metadata.at("bags_read_via_rosbag_view"), "bz2.bag (bz2-compressed)");
  for (const Transitions* t : {&streamed, &via_view, &bz2}) {
    ASSERT_EQ(t->rows(), single_chunk.rows());
    EXPECT_EQ(t->observations, single_chunk.observations);
    EXPECT_EQ(t->next_observations, single_chunk.next_observations);
    EXPECT_EQ(t->actions, single_chunk.actions);
    EXPECT_EQ(t->action_mask, single_chunk.action_mask);
  }
}

TEST_F(BagConverterTest, NanCommandsAndAbsentJointsAreMissing) {
  const std::string file = path("nan.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    for (int i = 0; i < 3; ++i) {
      const double t = 1.0 + 0.1 * i;
      std::vector<std::string> names = i == 1 ? std::vector<std::string>{"a"} : std::vector<std::string>{"a", "b"};
      std::vector<double> efforts = i == 1 ? std::vector<double>{5} : std::vector<double>{std::nan(""), 6};
      std::vector<double> zeros(names.size(), 0.0);
      bag.write("/joint_states", at(t), jointState(t, names, zeros, zeros, efforts));
    }
  });
  const Transitions t = convert(std::string(kBaseConfig) + "actions: {source: joint_state_effort}\n", {file});
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.action_mask(0, 0), 0);  // NaN effort
  EXPECT_EQ(t.actions(0, 0), 0.0f);
  EXPECT_EQ(t.action_mask(0, 1), 1);
  EXPECT_EQ(t.action_mask(1, 0), 1);
  EXPECT_EQ(t.action_mask(1, 1), 0);  // b absent from the message of 1.1
  EXPECT_EQ(t.actions(1, 1), 0.0f);
}

TEST_F(BagConverterTest, RewardTopicIsSampledAtTheNextState) {
  const std::string file = path("reward.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    for (int i = 0; i < 3; ++i) {
      const double t = 1.0 + 0.1 * i;
      bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {0, 0}, {0, 0}, {0, 0}));
      bag.write("/reward", at(t), float64(i + 0.5));
    }
  });
  const Transitions t = convert(
      std::string(kBaseConfig) + "actions: {source: joint_state_effort}\nrewards: {source: topic, topic: /reward}\n",
      {file});
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.rewards[0], 1.5f);
  EXPECT_EQ(t.rewards[1], 2.5f);
}

TEST_F(BagConverterTest, StepOutcomesGiveRewardsAndEpisodeEndsAndOnlyWholeEpisodesAreKept) {
  // As sim_node publishes: a state per tick (effort = 2 a, 4 b; a's velocity 20), the outcome of a step
  // stamped with the state it led to, each episode's final state. C loses its state of 1.8, D its outcome of 2.2.
  const std::string file = path("outcomes.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    const auto state = [&](double t) {
      bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {t, -t}, {20.0, 1.0}, {2.0 * t, -4.0 * t}));
    };
    const auto outcome = [&](double t, double reward, bool terminated, bool truncated) {
      corimp::StepOutcome message;
      message.header.stamp = at(t);
      message.reward = reward;
      message.terminated = terminated;
      message.truncated = truncated;
      bag.write("/outcome", at(t), message);
    };
    state(1.0), state(1.1), outcome(1.1, 1, false, false), state(1.2), outcome(1.2, 2, true, false);  // A: fell
    state(1.3), state(1.4), outcome(1.4, 3, false, false), state(1.5), outcome(1.5, 4, true, true);   // B: time limit
    state(1.6), state(1.7), outcome(1.7, 5, false, false), outcome(1.8, 6, false, false);             // C
    state(1.9), outcome(1.9, 7, false, false), state(2.0), outcome(2.0, 8, false, true);
    state(2.1), state(2.2), state(2.3), outcome(2.3, 10, true, false);  // D
    state(2.4), state(2.5), outcome(2.5, 11, true, false);              // E
  });
  ConversionReport report;
  const Transitions t = convert(R"(
joints: [a, b]
rate: 10
stale_after: 0.05
observations: {velocity_clip: 10}
actions: {source: joint_state_effort, effort_scale: [2, -4]}
rewards: {source: outcome}
episodes: {outcome_topic: /outcome, whole_only: true, gap: 0.05}
output: {metadata: {env: hopper}}
)",
                                {file}, &report);
  // A (1.0 1.1 | 1.1 1.2 terminal), B (1.3 1.4 | 1.4 1.5 timeout: a fall on the last step is a timeout), E (2.4 2.5)
  ASSERT_EQ(t.rows(), 5);
  const float first[] = {1.0f, 1.1f, 1.3f, 1.4f, 2.4f};
  const float rewards[] = {1, 2, 3, 4, 11};
  for (int r = 0; r < 5; ++r) {
    EXPECT_FLOAT_EQ(t.observations(r, 0), first[r]);
    EXPECT_FLOAT_EQ(t.next_observations(r, 0), first[r] + 0.1f);
    EXPECT_EQ(t.observations(r, 2), 10.0f);  // a's velocity, clipped
    EXPECT_EQ(t.qvel(r, 0), 20.0f);          // not in infos/qvel
    EXPECT_FLOAT_EQ(t.actions(r, 0), first[r]);
    EXPECT_FLOAT_EQ(t.actions(r, 1), first[r]);
    EXPECT_EQ(t.rewards[r], rewards[r]);
  }
  EXPECT_EQ(t.terminals.cast<int>(), (Eigen::Matrix<int, 5, 1>() << 0, 1, 0, 0, 1).finished());
  EXPECT_EQ(t.timeouts.cast<int>(), (Eigen::Matrix<int, 5, 1>() << 0, 0, 0, 1, 0).finished());
  // C is two segments either side of its gap, D lacks a reward
  EXPECT_EQ(report.discarded_episodes, 3);
  EXPECT_EQ(report.discarded_rows, 4);
  EXPECT_EQ(report.episodes, 3);
  EXPECT_EQ(t.metadata.at("env"), "hopper");
}

TEST_F(BagConverterTest, MetadataKeyOfTheConvertersOwn) {
  expectFailure(std::string(kBaseConfig) + "output: {metadata: {rows: '3'}}\n", {irregularBag("irregular.bag")},
                "output.metadata: 'rows' is written by the converter itself");
}

TEST_F(BagConverterTest, GymRewardFunctionMatchesHalfCheetahsFormula) {
  const std::vector<std::string> joints = {"rootx", "rootz",  "rooty", "bthigh", "bshin",
                                           "bfoot", "fthigh", "fshin", "ffoot"};
  const std::string file = path("cheetah.bag");
  const double x[] = {0.0, 0.3, 0.5};
  const std::vector<double> efforts[] = {{0.5, -0.5, 0, 0, 0, 1}, {2.0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}};
  writeBag(file, [&](rosbag::Bag& bag) {
    for (int i = 0; i < 3; ++i) {
      const double t = 1.0 + 0.05 * i;
      std::vector<double> position(9, 0.0), effort(9, 0.0);
      position[0] = x[i];
      std::copy(efforts[i].begin(), efforts[i].end(), effort.begin() + 3);
      bag.write("/joint_states", at(t), jointState(t, joints, position, std::vector<double>(9, 0.0), effort));
    }
  });
  const Transitions t = convert(R"(
joints: [rootx, rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot]
rate: 20
stale_after: 0.075
observations: {exclude_positions: [rootx]}
actions: {source: joint_state_effort, joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]}
rewards: {source: function, function: halfcheetah}
)",
                                {file});
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.stateDim(), 17);  // Gym's HalfCheetah observation: qpos[1:] + qvel
  EXPECT_EQ(t.actionDim(), 6);
  // forward velocity - 0.1 |clip(a, -1, 1)|^2 (the 2.0 is clipped to 1)
  EXPECT_FLOAT_EQ(t.rewards[0], float(0.3 / 0.05 - 0.1 * (0.25 + 0.25 + 1.0)));
  EXPECT_FLOAT_EQ(t.rewards[1], float(0.2 / 0.05 - 0.1 * 1.0));
}

TEST_F(BagConverterTest, NamelessJointStatesAreReadByIndex) {
  // As ur6dof's /joint_state: no names, no velocities; positions and efforts in a fixed order.
  const std::string file = path("nameless.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    for (int i = 0; i < 4; ++i) {
      const double t = 1.0 + 0.1 * i;
      bag.write("/joint_state", at(t), jointState(t, {}, {1.0 + i, 10.0 + i}, {}, {-1.0 * i, 0.5 * i}));
    }
  });
  const std::string config = std::string(kBaseConfig) +
                             "joints_by_index: true\nobservations: {joint_states_topic: /joint_state, velocities: "
                             "false}\nactions: {source: joint_state_effort}\n";
  ConversionReport report;
  const Transitions t = convert(config, {file}, &report);
  ASSERT_EQ(t.rows(), 3);
  ASSERT_EQ(t.stateDim(), 2);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(t.observations(r, 0), 1.0f + r);
    EXPECT_EQ(t.observations(r, 1), 10.0f + r);
    EXPECT_EQ(t.next_observations(r, 1), 11.0f + r);
    EXPECT_EQ(t.actions(r, 0), -1.0f * r);
    EXPECT_EQ(t.actions(r, 1), 0.5f * r);
  }
  EXPECT_EQ(report.stale_action_entries, 0);
  EXPECT_EQ(t.metadata.at("joints_by_index"), "true");
  // the same bag without the key, with velocities, or with a joint too many: one line saying what to set
  expectFailure(std::string(kBaseConfig) +
                    "observations: {joint_states_topic: /joint_state, velocities: false}\n"
                    "actions: {source: joint_state_effort}\n",
                {file},
                "topic '/joint_state' at 1.000000 s: a JointState without names (2 position values); set "
                "joints_by_index: true with joints (and actions.joints) in the order of its fields");
  expectFailure(std::string(kBaseConfig) +
                    "joints_by_index: true\nobservations: {joint_states_topic: /joint_state}\n"
                    "actions: {source: joint_state_effort}\n",
                {file}, "an empty velocity field; set observations.velocities: false");
  expectFailure(
      "joints: [a, b, c]\njoints_by_index: true\nobservations: {joint_states_topic: /joint_state, velocities: false}\n"
      "actions: {source: joint_state_effort, joints: [a, b]}\n",
      {file},
      "a JointState without names has 2 position values but joints lists 3 (joints_by_index reads them in order)");
  expectFailure(std::string(kBaseConfig) +
                    "joints_by_index: true\nobservations: {joint_states_topic: /joint_state, velocities: false}\n"
                    "actions: {source: joint_state_effort, joints: [a]}\n",
                {file}, "2 effort values but actions.joints lists 1");
}

TEST_F(BagConverterTest, NamedJointStateWithoutVelocitiesAsksToTurnThemOff) {
  const std::string file = path("no_velocity.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    for (int i = 0; i < 3; ++i) {
      const double t = 1.0 + 0.1 * i;
      bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {1.0 * i, 0}, {}, {1, 2}));
    }
  });
  expectFailure(std::string(kBaseConfig) + "actions: {source: joint_state_effort}\n", {file},
                "topic '/joint_states' at 1.000000 s: the JointState has positions but an empty velocity field; set "
                "observations.velocities: false");
  const Transitions t = convert(
      std::string(kBaseConfig) + "observations: {velocities: false}\nactions: {source: joint_state_effort}\n", {file});
  EXPECT_EQ(t.rows(), 2);
}

TEST_F(BagConverterTest, PhaseSamplesMidwayBetweenJitteredMessages) {
  // 10 Hz with ±2 ms of jitter: on the grid of the first message, 1.1 still holds it (1.101 comes later).
  const std::string file = path("jitter.bag");
  const double times[] = {1.000, 1.101, 1.199, 1.302};
  writeBag(file, [&](rosbag::Bag& bag) {
    for (int i = 0; i < 4; ++i)
      bag.write("/joint_states", at(times[i]), jointState(times[i], {"a", "b"}, {double(i), 0}, {0, 0}, {1.0 * i, 0}));
  });
  const std::string config = std::string(kBaseConfig) + "actions: {source: joint_state_effort}\n";
  const Transitions on_message = convert(config, {file});
  ASSERT_EQ(on_message.rows(), 3);
  EXPECT_EQ(on_message.observations(1, 0), 0.0f);  // the first message again
  // phase 0.5: samples at 1.05, 1.15, 1.25 take one message each (1.35 is past the last message)
  const Transitions midway = convert(config + "phase: 0.5\n", {file});
  ASSERT_EQ(midway.rows(), 2);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(midway.observations(r, 0), float(r));
    EXPECT_EQ(midway.next_observations(r, 0), float(r + 1));
    EXPECT_EQ(midway.actions(r, 0), float(r));
  }
  expectFailure(config + "phase: 1\n", {file}, "test config: 'phase' must be in [0, 1)");
}

TEST_F(BagConverterTest, BagsRecordedApartAreEpisodesOfTheirOwnOnGridsOfTheirOwn) {
  // Two recordings 100 s apart, the second 50 ms off the first one's grid; a third bag continues the second
  // 0.1 s after it ends (rosbag record --split): within episodes.gap, so the same recording.
  const auto states = [&](const std::string& name, double first, int count, double value) {
    writeBag(path(name), [&](rosbag::Bag& bag) {
      for (int i = 0; i < count; ++i) {
        const double t = first + 0.1 * i;
        bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {value + i, 0}, {0, 0}, {value - i, 0}));
      }
    });
    return path(name);
  };
  const std::string first = states("first.bag", 1.0, 4, 0.0);
  const std::string second = states("second.bag", 101.05, 4, 100.0);
  const std::string split = states("split.bag", 101.45, 2, 104.0);
  const std::string config = std::string(kBaseConfig) + "actions: {source: joint_state_effort}\n";
  ConversionReport report;
  const Transitions t = convert(config, {second, split, first}, &report);
  // first: samples 1.0 .. 1.3 -> 3 rows; second + split: 101.05 .. 101.55 -> 5 rows
  ASSERT_EQ(t.rows(), 8);
  const float expected[] = {0, 1, 2, 100, 101, 102, 103, 104};
  for (int r = 0; r < 8; ++r) {
    EXPECT_EQ(t.observations(r, 0), expected[r]) << r;
    EXPECT_EQ(t.next_observations(r, 0), expected[r] + 1) << r;
  }
  EXPECT_EQ(t.timeouts.cast<int>(), (Eigen::Matrix<int, 8, 1>() << 0, 0, 1, 0, 0, 0, 0, 1).finished());
  EXPECT_EQ(t.terminals.cast<int>().sum(), 0);
  EXPECT_EQ(report.recordings, 2);
  EXPECT_EQ(report.episodes, 2);
  EXPECT_EQ(report.dropped_samples, 0);
  EXPECT_EQ(report.stale_action_entries, 0);
  EXPECT_EQ(t.metadata.at("recordings"), "2");
  EXPECT_EQ(t.metadata.at("dropped_samples"), "0");
  // each alone: the same rows
  const Transitions alone = convert(config, {first});
  ASSERT_EQ(alone.rows(), 3);
  EXPECT_EQ(alone.observations, t.observations.topRows(3));
  EXPECT_EQ(alone.metadata.at("recordings"), "1");
}

TEST_F(BagConverterTest, WholeEpisodesOnlyCountsARecordingsStartAsAnEpisodeStart) {
  // Two recordings, each an episode that ends on /episode_end, then a tail the data's end cuts.
  const auto recording = [&](const std::string& name, double first) {
    writeBag(path(name), [&](rosbag::Bag& bag) {
      for (int i = 0; i < 6; ++i) {
        const double t = first + 0.1 * i;
        bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {first + i, 0}, {0, 0}, {1, 2}));
      }
      std_msgs::Bool fell;
      fell.data = true;
      bag.write("/episode_end", at(first + 0.25), fell);
    });
    return path(name);
  };
  ConversionReport report;
  const Transitions t = convert(std::string(kBaseConfig) +
                                    "actions: {source: joint_state_effort}\n"
                                    "episodes: {end_topic: /episode_end, whole_only: true}\n",
                                {recording("one.bag", 1.0), recording("two.bag", 51.0)}, &report);
  ASSERT_EQ(t.rows(), 4);
  const float first[] = {1, 2, 51, 52};
  for (int r = 0; r < 4; ++r) EXPECT_EQ(t.observations(r, 0), first[r]);
  EXPECT_EQ(t.terminals.cast<int>(), (Eigen::Vector4i() << 0, 1, 0, 1).finished());
  EXPECT_EQ(report.discarded_episodes, 2);  // the tails
  EXPECT_EQ(report.recordings, 2);
}

TEST_F(BagConverterTest, EffortLimitsBecomeTheActionBoundsInTheMetadata) {
  const std::string file = irregularBag("limits.bag");
  const Transitions t = convert(std::string(kBaseConfig) + "actions: {effort_limits: [87, 12.5]}\n", {file});
  EXPECT_EQ(t.metadata.at("action_low"), "-87,-12.5");
  EXPECT_EQ(t.metadata.at("action_high"), "87,12.5");
  // effort_scale divides them, as it divides the efforts
  const std::string scaled = path("scaled.bag");
  writeBag(scaled, [](rosbag::Bag& bag) {
    for (double t : {1.0, 1.1}) bag.write("/joint_states", at(t), jointState(t, {"a", "b"}, {0, 0}, {0, 0}, {87, -12}));
  });
  const Transitions s = convert(std::string(kBaseConfig) +
                                    "actions: {source: joint_state_effort, effort_scale: [2, -4], "
                                    "effort_limits: [87, 12]}\n",
                                {scaled});
  EXPECT_EQ(s.metadata.at("action_low"), "-43.5,-3");
  EXPECT_EQ(s.metadata.at("action_high"), "43.5,3");
  EXPECT_EQ(s.actions(0, 0), 43.5f);
  EXPECT_EQ(s.actions(0, 1), 3.0f);
  EXPECT_EQ(convert(kBaseConfig, {file}).metadata.count("action_low"), 0u);
  expectFailure(std::string(kBaseConfig) + "actions: {effort_limits: [87]}\n", {file},
                "test config: 'actions.effort_limits' lists 1 limits for 2 action joints");
  expectFailure(std::string(kBaseConfig) + "actions: {effort_limits: [87, 0]}\n", {file},
                "'actions.effort_limits' must be positive and finite");
  expectFailure(
      std::string(kBaseConfig) + "actions: {effort_limits: [87, 12]}\noutput: {metadata: {action_low: '-1,-1'}}\n",
      {file}, "output.metadata: 'action_low' is written by the converter itself from actions.effort_limits");
}

// ---- bad input ----

TEST_F(BagConverterTest, MissingBag) {
  expectFailure(kBaseConfig, {path("absent.bag")}, "absent.bag: no such bag file");
}

TEST_F(BagConverterTest, UnindexedBagAsksForReindex) {
  const std::string file = irregularBag("unindexed.bag");
  // An interrupted recording leaves index_pos = 0 in the bag header.
  std::fstream stream(file, std::ios::in | std::ios::out | std::ios::binary);
  std::string head(4096, '\0');
  stream.read(&head[0], head.size());
  const size_t field = head.find("index_pos=");
  ASSERT_NE(field, std::string::npos);
  stream.clear();
  stream.seekp(static_cast<std::streamoff>(field + 10));
  const char zeros[8] = {};
  stream.write(zeros, 8);
  stream.close();
  expectFailure(kBaseConfig, {file}, "run 'rosbag reindex " + file + "'");
}

TEST_F(BagConverterTest, TruncatedBagAsksForReindex) {
  const std::string file = irregularBag("truncated.bag");
  fs::resize_file(file, fs::file_size(file) * 2 / 3);
  expectFailure(kBaseConfig, {file}, "rosbag reindex");
}

TEST_F(BagConverterTest, ConfiguredTopicAbsentFromTheBag) {
  const std::string file = irregularBag("topics.bag");
  expectFailure(std::string(kBaseConfig) + "rewards: {source: topic, topic: /reward}\n", {file},
                "topic '/reward' (std_msgs/Float64) is not in the bag; it has /a/command, /b/command, /joint_states; "
                "fix rewards.topic");
}

TEST_F(BagConverterTest, AJointTheTopicDoesNotNameSaysWhatItNames) {
  expectFailure("joints: [a, c]\nrate: 10\nactions: {source: joint_state_effort}\n", {irregularBag("names.bag")},
                "no transitions: 'position:c' never arrived: /joint_states does not name 'c' (its last message names "
                "a,b); list those in joints");
}

TEST_F(BagConverterTest, TypeMismatch) {
  const std::string file = path("types.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    bag.write("/joint_states", at(1.0), float64(1.0));
    bag.write("/a/command", at(1.0), float64(1.0));
    bag.write("/b/command", at(1.0), float64(1.0));
  });
  expectFailure(kBaseConfig, {file}, "topic '/joint_states' is std_msgs/Float64, expected sensor_msgs/JointState");
}

TEST_F(BagConverterTest, OutOfOrderHeaderStamps) {
  const std::string file = path("order.bag");
  writeBag(file, [](rosbag::Bag& bag) {
    bag.write("/joint_states", at(1.0), jointState(1.0, {"a", "b"}, {0, 0}, {0, 0}));
    bag.write("/joint_states", at(1.1), jointState(0.9, {"a", "b"}, {0, 0}, {0, 0}));
    bag.write("/a/command", at(1.0), float64(1.0));
    bag.write("/b/command", at(1.0), float64(1.0));
  });
  expectFailure(std::string(kBaseConfig) + "time_source: header\n", {file},
                "topic '/joint_states': header stamps out of order (0.900000 s after 1.000000 s");
}

TEST_F(BagConverterTest, EmptyTimeWindow) {
  const std::string file = irregularBag("window.bag");
  expectFailure(std::string(kBaseConfig) + "window: {start: 100}\n", {file},
                "no messages on the configured topics in the time window");
}

TEST_F(BagConverterTest, UnknownConfigKey) {
  EXPECT_THROW(
      try { parseConverterConfig("joints: [a]\nrat: 10\n", "c.yaml"); } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "c.yaml: 'rat' is not a converter setting");
        throw;
      },
      Error);
}

}  // namespace
}  // namespace corimp
