// Group commands (std_msgs/Float64MultiArray, every joint in one message per step) through channel_dropper_node and
// imputer_node on ROS topics, in this process, under a clock the test sets: a 60-step stream with block drops
// (omitted as labelled entries, or sent as NaN) comes out of the imputer with every kept value bit-exact and every
// dropped one the Mean model's, once per step, on the repaired Float64MultiArray as on RepairedEffort; a shorter or
// labelled array marks the joints it lacks missing; a longer one, or one labelling an unknown joint, is dropped and
// counted on /diagnostics, and the node goes on; with a live context a step waits for its state, up to max_wait.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include "../group_command_message.h"
#include "node_test_support.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/ros/channel_dropper.h"
#include "corimp/ros/imputer_node.h"
#include "corimp/stream/mask_stream.h"

namespace corimp {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::string> kJoints = {"j0", "j1", "j2"};
const std::vector<double> kMeans = {0.5, 0.5, -0.25};  // test::threeChannelMean()

std::string meanModel() { return test::meanModelFile("test_group_command"); }
using test::advanceClock;
using test::spinUntil;

using test::groupCommand;

/// An ImputerNode reading group commands in namespace `ns`, with a ChannelDropper in front of it when `dropAs` is
/// given, and recorders of the repaired outputs. `maxWait` > 0: a context topic joint_states (which the Mean model
/// ignores, but a step still waits for its state) and that max_wait.
class Harness {
 public:
  Harness(const std::string& ns, const std::string& dropAs = "", double maxWait = 0.0)
      : nh_(ns), pnh_(ns + "/imputer"), dropperPnh_(ns + "/dropper") {
    const std::string input = dropAs.empty() ? "group/in" : "group/dropped";
    if (!dropAs.empty()) {
      dropperPnh_.setParam("input_type", "float64_multi_array");
      dropperPnh_.setParam("joints", kJoints);
      dropperPnh_.setParam("input_array_topic", "group/in");
      dropperPnh_.setParam("output_array_topic", "group/dropped");
      dropperPnh_.setParam("truth_array_topic", "group/truth");
      dropperPnh_.setParam("drop_as", dropAs);
      dropperPnh_.setParam("pattern", "block");
      dropperPnh_.setParam("dim_list", std::vector<int>{0, 2});
      dropperPnh_.setParam("rate", 0.4);
      dropperPnh_.setParam("seed", 3);
      dropperPnh_.setParam("horizon", 1000);
      dropper_ = std::make_unique<ChannelDropper>(nh_, dropperPnh_);
      EXPECT_TRUE(dropper_->initialize());
    }
    pnh_.setParam("model_file", meanModel());
    pnh_.setParam("joints", kJoints);
    pnh_.setParam("input_type", "float64_multi_array");
    pnh_.setParam("effort_array_topic", input);
    pnh_.setParam("rate", 100.0);
    pnh_.setParam("stale_after", 0.005);
    pnh_.setParam("max_wait", maxWait > 0.0 ? maxWait : 0.0025);
    pnh_.setParam("diagnostics_period", 0.2);
    if (maxWait > 0.0) pnh_.setParam("context_topic", "joint_states");
    node_ = std::make_unique<ImputerNode>(nh_, pnh_);
    EXPECT_TRUE(node_->initialize());
    input_ = nh_.advertise<std_msgs::Float64MultiArray>("group/in", 10);
    context_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
    subs_.push_back(nh_.subscribe<corimp::RepairedEffort>("repaired_effort", 100, [this](const auto& msg) {
      repaired_.push_back(*msg);
      for (double e : msg->effort) nan_ = nan_ || !std::isfinite(e);
    }));
    subs_.push_back(
        nh_.subscribe<std_msgs::Float64MultiArray>("repaired/effort_controller/command", 100, [this](const auto& msg) {
          arrays_.push_back(*msg);
          for (double e : msg->data) nan_ = nan_ || !std::isfinite(e);
        }));
    subs_.push_back(nh_.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10, [this](const auto& msg) {
      for (const auto& status : msg->status)
        if (status.name == pnh_.getNamespace() + ": live repair") diagnostics_.push_back(status);
    }));
    EXPECT_TRUE(spinUntil([this, maxWait] {
      bool ready = input_.getNumSubscribers() > 0 && (maxWait == 0.0 || context_.getNumSubscribers() > 0);
      for (const auto& sub : subs_) ready = ready && sub.getNumPublishers() > 0;
      return ready;
    }));
  }

  void publish(const std_msgs::Float64MultiArray& msg) { input_.publish(msg); }
  void publishState() {
    sensor_msgs::JointState msg;
    msg.header.stamp = ros::Time::now();
    msg.name = kJoints;
    msg.position = {0.1, 0.2, 0.3};
    msg.velocity = {0.0, 0.0, 0.0};
    context_.publish(msg);
  }

  /// waits for the next repaired message and its Float64MultiArray copy; returns it
  const corimp::RepairedEffort& next() {
    const std::size_t want = repaired_.size() + 1;
    EXPECT_TRUE(spinUntil([&] { return repaired_.size() >= want && arrays_.size() >= want; })) << "no repaired message";
    repaired_.resize(std::max(repaired_.size(), want));
    arrays_.resize(std::max(arrays_.size(), want));
    const corimp::RepairedEffort& msg = repaired_[want - 1];
    EXPECT_EQ(arrays_[want - 1].data, msg.effort);  // the repaired group command is the same step
    EXPECT_TRUE(arrays_[want - 1].layout.dim.empty());
    return msg;
  }

  std::size_t repairedCount() const { return repaired_.size(); }
  bool sawNaN() const { return nan_; }
  /// spins until a /diagnostics status has `key` equal to `value`
  bool awaitValue(const std::string& key, const std::string& value) const {
    return spinUntil([&] {
      for (const auto& status : diagnostics_)
        for (const auto& kv : status.values)
          if (kv.key == key && kv.value == value) return true;
      return false;
    });
  }

 private:
  ros::NodeHandle nh_, pnh_, dropperPnh_;
  std::unique_ptr<ChannelDropper> dropper_;
  std::unique_ptr<ImputerNode> node_;
  ros::Publisher input_, context_;
  std::vector<ros::Subscriber> subs_;
  std::vector<corimp::RepairedEffort> repaired_;
  std::vector<std_msgs::Float64MultiArray> arrays_;
  std::vector<diagnostic_msgs::DiagnosticStatus> diagnostics_;
  bool nan_ = false;
};

/// 60 steps through the dropper (j0 and j2 dropped together on 40% of the steps) and the imputer: one output per
/// step, kept values bit-exact, dropped ones the means, flagged.
void expectStreamRepaired(const std::string& dropAs) {
  Harness h("stream_" + dropAs, dropAs);
  MissingSpec spec;
  spec.pattern = MissingPattern::Block;
  spec.dim_list = {0, 2};
  spec.rate = 0.4;
  spec.seed = 3;
  const MaskStream mask(spec, 3, 1000);
  int dropped = 0;
  for (int step = 0; step < 60; ++step) {
    advanceClock(0.01);
    const std::vector<double> truth = {0.01 * step, 1.0 / (step + 3), -0.1 * std::sin(step)};
    h.publish(groupCommand(truth));
    const corimp::RepairedEffort& out = h.next();
    for (int j = 0; j < 3; ++j) {
      const bool kept = mask.kept(step, j);
      EXPECT_EQ(out.effort[j], kept ? truth[j] : kMeans[j]) << "step " << step << " joint " << j;
      EXPECT_EQ(out.observed[j], kept) << "step " << step << " joint " << j;
      EXPECT_EQ(out.imputed[j], !kept) << "step " << step << " joint " << j;
      dropped += kept ? 0 : 1;
    }
  }
  EXPECT_GT(dropped, 20);  // about 0.4 * 60 steps * 2 joints
  spinUntil([] { return false; }, 0.05);
  EXPECT_EQ(h.repairedCount(), 60u) << "one output per step";
  EXPECT_FALSE(h.sawNaN());
}

TEST(GroupCommandNode, AStreamThroughTheDropperOmittingIsRepaired) { expectStreamRepaired("omit"); }
TEST(GroupCommandNode, AStreamThroughTheDropperSendingNaNIsRepaired) { expectStreamRepaired("nan"); }

// The same rules as per-joint topics: a sender repeating its array within a step (a storm of copies; three, within
// the subscription's queue_size of 4) makes one step, not one per copy, and the copies are counted.
TEST(GroupCommandNode, CopiesOfAnArrayWithinAStepAreOneStep) {
  Harness h("copies");
  advanceClock(0.01);
  for (int copy = 0; copy < 3; ++copy) h.publish(groupCommand({0.3, kNaN, 0.1}));
  EXPECT_EQ(h.next().effort, (std::vector<double>{0.3, kMeans[1], 0.1}));
  spinUntil([] { return false; }, 0.05);
  EXPECT_EQ(h.repairedCount(), 1u) << "a copy within half a period is no step";
  EXPECT_TRUE(h.awaitValue("repeated group commands", "2"));
  advanceClock(0.01);
  h.publish(groupCommand({0.4, 0.2, 0.1}));  // the next step
  EXPECT_EQ(h.next().effort, (std::vector<double>{0.4, 0.2, 0.1}));
}

TEST(GroupCommandNode, ShorterAndLabelledArraysMarkTheJointsTheyLackMissing) {
  Harness h("layouts");
  advanceClock(0.01);
  h.publish(groupCommand({0.1, 1.0 / 3.0, -0.7}));
  EXPECT_EQ(h.next().effort, (std::vector<double>{0.1, 1.0 / 3.0, -0.7}));
  advanceClock(0.01);
  h.publish(groupCommand({0.2}));  // j1, j2 not sent
  const corimp::RepairedEffort& shorter = h.next();
  EXPECT_EQ(shorter.effort, (std::vector<double>{0.2, 0.5, -0.25}));
  EXPECT_EQ(shorter.imputed, (std::vector<std::uint8_t>{0, 1, 1}));
  advanceClock(0.01);
  h.publish(groupCommand({0.9, 0.8}, {"j2", "j1"}));  // j0 not named
  const corimp::RepairedEffort& labelled = h.next();
  EXPECT_EQ(labelled.effort, (std::vector<double>{0.5, 0.8, 0.9}));
  EXPECT_EQ(labelled.imputed, (std::vector<std::uint8_t>{1, 0, 0}));
  advanceClock(0.01);
  h.publish(groupCommand({kNaN, 0.3, 0.4}));
  const corimp::RepairedEffort& nan = h.next();
  EXPECT_EQ(nan.effort, (std::vector<double>{0.5, 0.3, 0.4}));
  EXPECT_FALSE(h.sawNaN());
}

TEST(GroupCommandNode, BadArraysAreDroppedAndCounted) {
  Harness h("bad");
  advanceClock(0.01);
  h.publish(groupCommand({0.1, 0.2, 0.3}));
  h.next();
  // a longer array and a label that is no joint: nothing is repaired from them (within the watchdog's period)
  advanceClock(0.005);
  h.publish(groupCommand({1.0, 2.0, 3.0, 4.0}));
  h.publish(groupCommand({1.0, 2.0}, {"j0", "elbow"}));
  spinUntil([] { return false; }, 0.1);
  EXPECT_EQ(h.repairedCount(), 1u);
  EXPECT_TRUE(h.awaitValue("bad group commands", "2"));
  // and the next good one is a step as usual
  advanceClock(0.005);
  h.publish(groupCommand({0.4, 0.5, 0.6}));
  EXPECT_EQ(h.next().effort, (std::vector<double>{0.4, 0.5, 0.6}));
}

TEST(GroupCommandNode, AStepWaitsForALiveContextsStateUpToMaxWait) {
  Harness h("context", "", 0.3);
  advanceClock(0.01);
  h.publishState();
  spinUntil([] { return false; }, 0.05);
  h.publish(groupCommand({0.1, 0.2, 0.3}));
  h.next();
  // the context is live now: the next step's command waits for its state, sent after it
  advanceClock(0.01);
  h.publish(groupCommand({0.4, 0.5, 0.6}));
  spinUntil([] { return false; }, 0.1);
  EXPECT_EQ(h.repairedCount(), 1u) << "ticked before its state";
  h.publishState();
  EXPECT_EQ(h.next().effort, (std::vector<double>{0.4, 0.5, 0.6}));
  // a state that never comes: the step goes out once max_wait (0.3 s of wall time) is over
  advanceClock(0.01);
  const ros::WallTime sent = ros::WallTime::now();
  h.publish(groupCommand({0.7, 0.8, 0.9}));
  EXPECT_EQ(h.next().effort, (std::vector<double>{0.7, 0.8, 0.9}));
  EXPECT_GE((ros::WallTime::now() - sent).toSec(), 0.3);
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_group_command_node");
  ros::NodeHandle nh;
  ros::Time::setNow(ros::Time(10.0));  // simulated time (use_sim_time in the .test): the test moves the clock
  return RUN_ALL_TESTS();
}
