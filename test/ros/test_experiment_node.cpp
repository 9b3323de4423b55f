// launch/experiment.launch as a lab runs it: experiment_node runs the smoke grid and reports on
// /experiment_progress — started first, a step message as each step ends with the counts growing, and
// a last message (done, finished) with every cell done; its results.csv then holds both cells, scored.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include "corimp/ExperimentProgress.h"

namespace {

std::string workDir;

TEST(ExperimentNode, RunsTheSmokeGridAndReportsEveryStep) {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<corimp::ExperimentProgress> messages;
  ros::Subscriber sub = nh.subscribe<corimp::ExperimentProgress>("/experiment_progress", 1000, [&](const auto& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(*msg);
  });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(170.0);
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!messages.empty() && messages.back().done) break;
    }
    ASSERT_LT(ros::WallTime::now(), deadline) << "no final message";
    ros::WallDuration(0.1).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  // The publisher latches, so a late subscriber still sees the latest message; the first we see may
  // be later than "started" only if we connected late.
  const corimp::ExperimentProgress& last = messages.back();
  EXPECT_EQ(last.event, "finished") << last.message;
  EXPECT_EQ(last.experiment, "smoke");
  EXPECT_EQ(last.cells_total, 2);
  EXPECT_EQ(last.cells_done, 2);
  EXPECT_EQ(last.cells_failed, 0);
  EXPECT_EQ(last.steps_done, last.steps_total);
  int steps_reported = 0;
  for (std::size_t i = 1; i < messages.size(); ++i) {
    EXPECT_GE(messages[i].steps_done, messages[i - 1].steps_done);
    steps_reported += messages[i].event == "step";
  }
  EXPECT_GE(steps_reported, 1);

  std::ifstream csv(workDir + "/run/results.csv");
  ASSERT_TRUE(csv) << "no results.csv";
  std::string header, line;
  std::getline(csv, header);
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_NE(line.find(",done,"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 2);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_experiment_node");
  if (argc > 1) workDir = argv[1];
  return RUN_ALL_TESTS();
}
