// A real robot's bag live through the chain (launch/real_replay.launch: rosbag play -> channel_dropper ->
// imputer_node): every message of the bag gets exactly one repaired output carrying its stamp, nothing published is
// NaN, observed torques pass through bit for bit, and the repaired RMSE on the dropped channels beats zero-fill and
// stays below a bound measured on this bag (docs/results/real/live.md). A RepairMonitor inside the test pairs the
// repairs with the dropper's truth by stamp. With stall_seconds, the test stops imputer_node (SIGSTOP) for that long
// mid-bag, as a loaded machine deschedules it now and then: no step may be lost for it.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <thread>

#include "corimp/ros/repair_monitor.h"

namespace corimp {
namespace {

/// The pid of the process roslaunch started as node `name` (its argv holds __name:=name), or -1.
pid_t nodePid(const std::string& name) {
  const std::string arg = "__name:=" + name;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = entry.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "cmdline", std::ios::binary);
    const std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(arg + '\0') != std::string::npos) return static_cast<pid_t>(std::stol(pid));
  }
  return -1;
}

/// Stops node `name` for `seconds` (SIGSTOP, then SIGCONT): the node is descheduled, its input piles up.
bool stallNode(const std::string& name, double seconds) {
  const pid_t pid = nodePid(name);
  if (pid <= 0 || kill(pid, SIGSTOP) != 0) return false;
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  return kill(pid, SIGCONT) == 0;
}

TEST(RealReplay, EveryStepRepairedOnceByStampAndBetterThanZeroFill) {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string bagPath, topic = "/franka_state_controller/joint_states", mode = "causal";
  double maxRmse = 0.0, seconds = 40.0, stallSeconds = 0.0;
  int stallAtStep = 600;
  ASSERT_TRUE(pnh.getParam("bag", bagPath));
  ASSERT_TRUE(pnh.getParam("max_rmse", maxRmse));
  pnh.param("topic", topic, topic);
  pnh.param("context_mode", mode, mode);
  pnh.param("seconds", seconds, seconds);
  pnh.param("stall_seconds", stallSeconds, stallSeconds);
  pnh.param("stall_at_step", stallAtStep, stallAtStep);

  // the steps of the bag, by stamp
  std::map<ros::Time, int> repairsOf;
  {
    rosbag::Bag bag(bagPath);
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : view) repairsOf[m.instantiate<sensor_msgs::JointState>()->header.stamp] = 0;
  }
  ASSERT_GT(repairsOf.size(), 100u);

  // A message whose stamp is no bag step's is a tick without input (the watchdog's, stamped with its time): once
  // the bag has ended, every 1 / rate by design (a dead link still gets commands), but none while it plays.
  std::uint64_t foreign = 0, nonfinite = 0, jointStates = 0, answeredSteps = 0;
  ros::Subscriber repaired = nh.subscribe<corimp::RepairedEffort>("repaired_effort", 1000, [&](const auto& msg) {
    const auto step = repairsOf.find(msg->header.stamp);
    if (step == repairsOf.end()) {
      foreign += answeredSteps < repairsOf.size() ? 1 : 0;
    } else {
      answeredSteps += step->second++ == 0 ? 1 : 0;
    }
    for (double e : msg->effort) nonfinite += std::isfinite(e) ? 0 : 1;
  });
  ros::Subscriber repairedStates =
      nh.subscribe<sensor_msgs::JointState>("repaired_joint_states", 1000, [&](const auto& msg) {
        jointStates += repairsOf.count(msg->header.stamp);
        for (double e : msg->effort) nonfinite += std::isfinite(e) ? 0 : 1;
      });
  RepairMonitor monitor(nh, ros::NodeHandle(pnh, "monitor"));  // its params: config/franka_monitor.yaml
  ASSERT_TRUE(monitor.initialize());

  // until every step is answered (delayed: the last row goes out when its s_{t+1} is overdue) or time is up
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  bool stalled = false;
  while (ros::ok() && ros::WallTime::now() < end && answeredSteps < repairsOf.size()) {
    ros::spinOnce();
    if (stallSeconds > 0.0 && !stalled && answeredSteps >= static_cast<std::uint64_t>(stallAtStep)) {
      ASSERT_TRUE(stallNode("imputer_node", stallSeconds)) << "no imputer_node process to stall";
      std::printf("real_replay: imputer_node stopped for %.3f s after %llu answered steps\n", stallSeconds,
                  static_cast<unsigned long long>(answeredSteps));
      stalled = true;
    }
    ros::WallDuration(0.001).sleep();
  }
  EXPECT_EQ(stalled, stallSeconds > 0.0) << "the bag ended before step " << stallAtStep;
  ros::WallTime settle = ros::WallTime::now() + ros::WallDuration(0.5);  // a duplicate would come now
  while (ros::ok() && ros::WallTime::now() < settle) {
    ros::spinOnce();
    ros::WallDuration(0.001).sleep();
  }
  monitor.print();

  std::uint64_t missing = 0, repeated = 0, index = 0;
  std::string where;  // the first missing steps' places in the bag: at its start, the chain was not yet connected
  for (const auto& step : repairsOf) {
    if (step.second == 0 && ++missing <= 5) where += " " + std::to_string(index);
    repeated += step.second > 1 ? 1 : 0;
    ++index;
  }
  EXPECT_EQ(missing, 0u) << "bag steps without a repaired message of their stamp, the first at steps" << where;
  EXPECT_EQ(repeated, 0u) << "bag steps repaired more than once";
  // A watchdog tick (1.5 periods, 51 ms, without input) is the node's answer to a late step; rosbag play on a loaded
  // 2-core machine is now and then that late (2 such ticks seen in one suite run of 394 steps, none in others).
  EXPECT_LE(foreign, repairsOf.size() / 100)
      << "ticks without input (stamped with no bag step's stamp) while the bag played";
  EXPECT_EQ(jointStates, repairsOf.size()) << "repaired_joint_states: one per step";
  EXPECT_EQ(nonfinite, 0u) << "NaN or inf published";
  EXPECT_EQ(monitor.scoredTicks(), repairsOf.size()) << "steps the monitor paired with their truth by stamp";

  // the dropped channels' errors (the joints the model filled) and the pass-through of the others
  RepairErrors dropped;
  const std::vector<RepairErrors>& joints = monitor.perJoint();
  for (const RepairErrors& e : joints) {
    if (e.imputed == 0) continue;
    dropped.imputed += e.imputed;
    dropped.sse_model += e.sse_model;
    dropped.sse_zero += e.sse_zero;
    dropped.sse_hold += e.sse_hold;
  }
  const RepairErrors& total = monitor.total();
  std::printf(
      "real_replay: context_mode %s: repaired RMSE %.4f Nm, hold-last %.4f, zero-fill %.4f over %llu dropped "
      "entries; bound %.3f\n",
      mode.c_str(), dropped.rmseModel(), dropped.rmseHold(), dropped.rmseZero(),
      static_cast<unsigned long long>(dropped.imputed), maxRmse);
  std::fflush(stdout);
  ASSERT_GT(dropped.imputed, 50u);
  EXPECT_GT(total.observed, 1000u);
  EXPECT_EQ(total.observed_max_abs_error, 0.0) << "observed torques must pass through bit for bit";
  EXPECT_LT(dropped.rmseModel(), dropped.rmseZero());
  EXPECT_LT(dropped.rmseModel(), maxRmse) << "the measured regression bound";
  EXPECT_LT(dropped.rmseModel(), dropped.rmseHold()) << "the learned repair must beat holding the last value";
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_real_replay");
  return RUN_ALL_TESTS();
}
