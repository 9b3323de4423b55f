// actions.source float64_multi_array: std_msgs/Float64MultiArray group commands (one message per step for every
// action joint) in bags written here with the rosbag C++ API convert to exact arrays, in joint order or labelled,
// with NaN and a shorter array missing at once; ROS 2 bags (the rosbags-rs fixtures, read in place) convert their
// Float64MultiArray alike in both storages; a longer array or an unknown joint's label is one line and no file.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>

#include <cmath>
#include <filesystem>

#include "group_command_message.h"
#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/ros/bag_converter.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

namespace fs = std::filesystem;

ros::Time at(int centiseconds) { return ros::Time(centiseconds / 100, (centiseconds % 100) * 10'000'000u); }

using test::groupCommand;

/// Joints a, b, c at 10 Hz; the group command on /effort_controller/command, on record time.
const char* kConfig = R"(
joints: [a, b, c]
rate: 10
stale_after: 0.15
time_source: record
actions: {source: float64_multi_array, array_topic: /effort_controller/command}
)";

class BagGroupCommandTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  /// joint states at 1.00, 1.10, ... (5 of them) and the commands `commands[i]` 2 ms after state i
  std::string bag(const std::vector<std_msgs::Float64MultiArray>& commands) {
    const std::string file = path("group.bag");
    rosbag::Bag out(file, rosbag::bagmode::Write);
    for (int i = 0; i < 5; ++i) {
      sensor_msgs::JointState state;
      state.header.stamp = at(100 + 10 * i);
      state.name = {"a", "b", "c"};
      state.position = {1.0 * i, 2.0 * i, 3.0 * i};
      state.velocity = {0.0, 0.0, 0.0};
      out.write("/joint_states", state.header.stamp, state);
      if (i < static_cast<int>(commands.size()))
        out.write("/effort_controller/command", state.header.stamp + ros::Duration(0.002), commands[i]);
    }
    out.close();
    return file;
  }

  Transitions convert(const std::string& yaml, const std::vector<std::string>& bags) {
    BagConverter converter(parseConverterConfig(yaml, "test config"), bags);
    converter.convert(path("out.hdf5"));
    return readDataset(path("out.hdf5"));
  }

  void expectFailure(const std::string& bag_path, const std::string& message) {
    try {
      BagConverter converter(parseConverterConfig(kConfig, "test config"), {bag_path});
      converter.convert(path("out.hdf5"));
      ADD_FAILURE() << "no error, expected: " << message;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
    EXPECT_FALSE(fs::exists(path("out.hdf5")));
  }

  std::string dir_;
};

TEST_F(BagGroupCommandTest, ArraysInJointOrderOrLabelledWithNanAndShortArraysMissing) {
  const double nan = std::nan("");
  const Transitions t = convert(kConfig, {bag({groupCommand({1.0, 2.0, 3.0}),         // in joint order
                                               groupCommand({4.0, nan, 6.0}),         // b NaN
                                               groupCommand({7.0}),                   // b, c not sent
                                               groupCommand({9.0, 8.0}, {"c", "a"}),  // labelled, b not named
                                               groupCommand({1.5, 2.5, 3.5}, {"b", "c", "a"})})});
  ASSERT_EQ(t.rows(), 4);  // 5 states: 4 transitions
  // the samples at 1.0, 1.1, ... come 2 ms before their step's command: zoh takes the step before's, and the sample
  // at 1.0 has none yet
  const float expect[4][3] = {{0, 0, 0}, {1, 2, 3}, {4, 0, 6}, {7, 0, 0}};
  const int mask[4][3] = {{0, 0, 0}, {1, 1, 1}, {1, 0, 1}, {1, 0, 0}};
  for (int r = 0; r < 4; ++r)
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(t.actions(r, j), expect[r][j]) << "row " << r << " joint " << j;
      EXPECT_EQ(t.action_mask(r, j), mask[r][j]) << "row " << r << " joint " << j;
    }
  EXPECT_EQ(t.metadata.at("action_source"), "float64_multi_array: /effort_controller/command");
  EXPECT_EQ(t.metadata.at("messages_per_topic"), "/effort_controller/command:5,/joint_states:5");
}

TEST_F(BagGroupCommandTest, LabelledLayoutsReachTheirJoints) {
  // phase 0.5 samples between the messages: each row holds the command sent with its state
  const std::string yaml = std::string(kConfig) + "phase: 0.5\n";
  const Transitions t = convert(
      yaml, {bag({groupCommand({9.0, 8.0}, {"c", "a"}), groupCommand({1.5, 2.5, 3.5}, {"b", "c", "a"}),
                  groupCommand({-1.0, -2.0, -3.0}), groupCommand({0.25, 0.5, 0.75}), groupCommand({5.0, 6.0, 7.0})})});
  ASSERT_EQ(t.rows(), 3);  // the samples at 1.05 .. 1.35 (1.45 is past the last message)
  EXPECT_EQ(t.actions(0, 0), 8.0f);
  EXPECT_EQ(t.action_mask(0, 1), 0);
  EXPECT_EQ(t.actions(0, 2), 9.0f);
  EXPECT_EQ(t.actions(1, 0), 3.5f);
  EXPECT_EQ(t.actions(1, 1), 1.5f);
  EXPECT_EQ(t.actions(1, 2), 2.5f);
  EXPECT_EQ(t.actions(2, 1), -2.0f);
  EXPECT_EQ(t.actions(2, 2), -3.0f);
  EXPECT_EQ(t.action_mask.cast<int>().sum(), 8);
}

TEST_F(BagGroupCommandTest, ALongerArrayIsOneLine) {
  expectFailure(bag({groupCommand({1.0, 2.0, 3.0, 4.0})}),
                "topic '/effort_controller/command': the Float64MultiArray recorded at 1.002000 s: the array has 4 "
                "values, 'joints' lists 3 (a,b,c); send one value per joint in that order, or label each entry with "
                "its joint (actions.array_topic, actions.joints)");
}

TEST_F(BagGroupCommandTest, ALabelNamingAnUnknownJointIsOneLine) {
  expectFailure(bag({groupCommand({1.0, 2.0}, {"a", "elbow"})}),
                "topic '/effort_controller/command': the Float64MultiArray recorded at 1.002000 s: layout.dim[1] names "
                "joint 'elbow', which is not in 'joints' (a,b,c) (actions.array_topic, actions.joints)");
}

TEST_F(BagGroupCommandTest, ConfigNeedsTheArrayTopic) {
  try {
    parseConverterConfig("joints: [a]\nactions: {source: float64_multi_array}\n", "test config");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("array_topic"), std::string::npos) << e.what();
  }
}

/// The rosbags-rs twins of ../shared/data/ros2: two Float64MultiArray [1.11, 2.22, 3.33] with a layout describing
/// the array itself ({label: x, size: 3}), so in joint order, record time next to their JointStates.
TEST_F(BagGroupCommandTest, Ros2BagsInBothStoragesConvertAlike) {
  const std::string root = std::string(CORIMP_TEST_DIR) + "/../../shared/data/ros2/rosbags-rs/";
  if (!fs::exists(root)) GTEST_SKIP() << root << " is not there";
  const std::string yaml = R"(
joints: [joint1, joint2, joint3]
rate: 0.5
time_source: record
stale_after: 10.0
observations: {joint_states_topic: /test/sensor_msgs/joint_state}
actions: {source: float64_multi_array, array_topic: /test/std_msgs/float64_multi_array}
episodes: {gap: 20.0}
)";
  const Transitions mcap = convert(yaml, {root + "test_bag_mcap"});
  // JointStates at 329.10 and 338.50 s (record time, less 1749315000), the arrays at 331.90 and 341.30: the samples
  // at 329.10 and 331.10 come before the first array
  ASSERT_EQ(mcap.rows(), 6);
  EXPECT_EQ(mcap.action_mask.topRows(2).cast<int>().sum(), 0);
  for (Eigen::Index r = 2; r < mcap.rows(); ++r) {
    EXPECT_EQ(mcap.actions(r, 0), 1.11f);
    EXPECT_EQ(mcap.actions(r, 1), 2.22f);
    EXPECT_EQ(mcap.actions(r, 2), 3.33f);
    EXPECT_EQ(mcap.action_mask.row(r).cast<int>().sum(), 3);
  }
  const Transitions sqlite = convert(yaml, {root + "test_bag_sqlite3"});
  EXPECT_EQ(sqlite.actions, mcap.actions);
  EXPECT_EQ(sqlite.action_mask, mcap.action_mask);
  EXPECT_EQ(sqlite.observations, mcap.observations);
}

}  // namespace
}  // namespace corimp
