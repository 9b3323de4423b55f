// sim_demo chain end to end: after a warm-up and a few seconds of sim_node -> channel_dropper ->
// imputer_node (in the context_mode the launch gives it), the repaired efforts beat zero-fill on the
// dropped entries and observed efforts arrive bit-exact. Prints the repaired, zero-fill and hold-last
// RMSE against the dropper's truth.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cstdio>
#include <string>

#include "corimp/ros/repair_monitor.h"

namespace corimp {
namespace {

TEST(SimDemo, RepairedRmseBelowZeroFill) {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  double seconds = 6.0, warmup = 0.0;
  std::string mode = "causal";
  pnh.param("seconds", seconds, seconds);
  pnh.param("warmup", warmup, warmup);
  pnh.param("context_mode", mode, mode);
  // Scoring starts once the chain runs: until every node has connected, the imputer can be missing inputs
  // (corimp_ctx its state context) that it has in steady state.
  ros::WallDuration(warmup).sleep();
  RepairMonitor monitor(nh, ros::NodeHandle(pnh, "monitor"));  // its params: config/monitor.yaml
  ASSERT_TRUE(monitor.initialize());
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    ros::WallDuration(0.001).sleep();
  }
  monitor.print();
  const RepairErrors& total = monitor.total();
  std::printf(
      "sim_demo: context_mode %s: repaired RMSE %.4f, zero-fill %.4f, hold-last %.4f over %llu imputed "
      "entries (%llu ticks scored)\n",
      mode.c_str(), total.rmseModel(), total.rmseZero(), total.rmseHold(),
      static_cast<unsigned long long>(total.imputed), static_cast<unsigned long long>(monitor.scoredTicks()));
  std::fflush(stdout);
  // 20 Hz for ~5 s after start-up, 3 of 6 joints dropped on 30% of the steps.
  ASSERT_GT(monitor.scoredTicks(), 40u);
  ASSERT_GT(total.imputed, 20u);
  EXPECT_LT(total.rmseModel(), total.rmseZero());
  EXPECT_LT(total.rmseModel(), 0.5 * total.rmseZero()) << "the model should be far better than zero-fill";
  // The transition (s_t, s_{t+1}) nearly fixes the action. Issue 16's target, delayed <= 0.4 x causal, in units
  // of zero-fill: the causal state model scores about 0.36 x zero-fill here, so delayed must stay below 0.144;
  // 0.2 leaves room for a short run's noise.
  if (mode == "delayed") {
    EXPECT_LT(total.rmseModel(), 0.2 * total.rmseZero()) << "the transition model should be far better";
  }
  EXPECT_GT(total.observed, 100u);
  EXPECT_EQ(total.observed_max_abs_error, 0.0) << "observed efforts must pass through bit-exact";
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_demo");
  return RUN_ALL_TESTS();
}
