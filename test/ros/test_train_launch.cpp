// launch/train.launch as a lab runs it, stage both: train_imputer_node fits CORIMP on a dataset with a
// dropped channel and writes the model and the repaired dataset; train_agent_node waits for that file
// and trains TD3+BC on it. Both report on /training_progress: the imputer once per epoch, the agent at
// progress periods and evaluations, each with increasing steps and a final done message. Then every
// output is used: the model imputes the dataset, the final actor fits Hopper and scores what its last
// evaluation said.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <nlohmann/json.hpp>

#include "corimp/TrainingProgress.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/model_file.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/rl/evaluation.h"
#include "corimp/rl/policy_file.h"
#include "corimp/sim/make_env.h"
#include "../test_fixtures.h"

namespace corimp {
namespace {

namespace fs = std::filesystem;

std::string workDir;

struct Progress {
  std::mutex mutex;
  std::map<std::string, std::vector<TrainingProgress>> byJob;
};

std::vector<TrainingProgress> messagesOf(Progress& progress, const std::string& job) {
  std::lock_guard<std::mutex> lock(progress.mutex);
  return progress.byJob[job];
}

bool finished(Progress& progress, const std::string& job) {
  const std::vector<TrainingProgress> messages = messagesOf(progress, job);
  return !messages.empty() && messages.back().done;
}

TEST(TrainLaunch, ImputerThenAgentReportProgressAndWriteUsableOutputs) {
  ros::NodeHandle nh;
  Progress progress;
  ros::Subscriber sub = nh.subscribe<TrainingProgress>("/training_progress", 10000, [&](const auto& msg) {
    std::lock_guard<std::mutex> lock(progress.mutex);
    progress.byJob[msg->job].push_back(*msg);
  });
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // Both jobs wait for their data; the dataset appears only once both publishers are connected, so
  // no message is lost.
  const ros::WallTime connectDeadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while (sub.getNumPublishers() < 2 && ros::WallTime::now() < connectDeadline) ros::WallDuration(0.05).sleep();
  ASSERT_EQ(sub.getNumPublishers(), 2u) << "imputer_training and agent_training publish /training_progress";
  fs::create_directories(workDir);
  const Transitions gappy = test::gappyHopperDataset();
  writeDataset(workDir + "/gappy.hdf5", gappy);

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(90.0);
  while (!(finished(progress, "/imputer_training") && finished(progress, "/agent_training")) &&
         ros::WallTime::now() < deadline)
    ros::WallDuration(0.05).sleep();

  // ---- imputer: started, then epochs 1, 2, ... with finite losses, then finished ----
  const std::vector<TrainingProgress> imputer = messagesOf(progress, "/imputer_training");
  ASSERT_GE(imputer.size(), 3u);
  ASSERT_TRUE(imputer.back().done);
  EXPECT_EQ(imputer.back().event, "finished") << imputer.back().message;
  EXPECT_EQ(imputer.front().event, "started");
  EXPECT_EQ(imputer.front().task, "imputer");
  EXPECT_EQ(imputer.front().algorithm, "corimp");
  for (std::size_t i = 1; i + 1 < imputer.size(); ++i) {
    EXPECT_EQ(imputer[i].event, "epoch");
    EXPECT_EQ(imputer[i].step, static_cast<std::int64_t>(i)) << "one message per epoch, in order";
    EXPECT_EQ(imputer[i].total_steps, 60);
    ASSERT_EQ(imputer[i].loss_names.size(), 2u);
    EXPECT_TRUE(std::isfinite(imputer[i].loss_values[0]) && std::isfinite(imputer[i].loss_values[1]));
  }
  EXPECT_LT(imputer[imputer.size() - 2].best_score, imputer[1].loss_values[1]) << "validation loss went down";

  // The model imputer_node would load: it records the joints and fills a2 = (a0 + a1) / 2 closely.
  const std::string modelFile = workDir + "/out/corimp.h5";
  EXPECT_EQ(readModelFile(modelFile).attribute("joint_names"), "thigh_joint,leg_joint,foot_joint");
  const std::unique_ptr<Imputer> model = loadImputer(modelFile);
  EXPECT_EQ(model->name(), "corimp");
  const MatrixF filled = model->impute(gappy.actions, gappy.action_mask, MatrixF(gappy.rows(), 0));
  double squared = 0.0;
  int missing = 0;
  for (Eigen::Index i = 0; i < gappy.rows(); ++i) {
    if (gappy.action_mask(i, 2) != 0) continue;
    const double truth = 0.5 * (gappy.actions(i, 0) + gappy.actions(i, 1));
    squared += (filled(i, 2) - truth) * (filled(i, 2) - truth);
    ++missing;
  }
  EXPECT_LT(std::sqrt(squared / missing), 0.05) << "RMSE over the dropped entries (zero-filling gives ~0.4)";
  const Transitions repaired = readDataset(workDir + "/out/repaired-corimp.hdf5");
  EXPECT_EQ(repaired.metadata.at("imputed_by"), "corimp");
  EXPECT_TRUE(repaired.actions.isApprox(filled)) << "the repaired file holds the model's imputations";

  // ---- agent: steps never go back, evaluations at 100, 200, 300, finished at 300 ----
  const std::vector<TrainingProgress> agent = messagesOf(progress, "/agent_training");
  ASSERT_GE(agent.size(), 4u);
  ASSERT_TRUE(agent.back().done);
  EXPECT_EQ(agent.back().event, "finished") << agent.back().message;
  EXPECT_EQ(agent.front().event, "started");
  EXPECT_EQ(agent.front().step, 0);
  std::vector<std::int64_t> evaluations;
  for (std::size_t i = 1; i < agent.size(); ++i) {
    EXPECT_GE(agent[i].step, agent[i - 1].step);
    EXPECT_EQ(agent[i].total_steps, 300);
    if (agent[i].event == "evaluation") evaluations.push_back(agent[i].eval_step);
  }
  EXPECT_EQ(evaluations, (std::vector<std::int64_t>{100, 200, 300}));
  const TrainingProgress& last = agent.back();
  EXPECT_EQ(last.step, 300);
  EXPECT_TRUE(last.evaluated);
  EXPECT_EQ(last.algorithm, "td3bc");
  EXPECT_NE(std::find(last.loss_names.begin(), last.loss_names.end(), "critic_loss"), last.loss_names.end());

  // train_agent's run directory, and the final actor loads, fits the env and scores its last evaluation.
  const fs::path run = fs::path(workDir) / "out" / "td3bc";
  for (const char* file : {"curve.csv", "curve.json", "checkpoint.h5", "actor_best.h5", "actor_final.h5",
                           "summary.json", "snapshots/actor_000000300.h5"})
    EXPECT_TRUE(fs::exists(run / file)) << file;
  std::ifstream summaryFile(run / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summaryFile);
  EXPECT_EQ(summary["steps"], 300);
  EXPECT_EQ(summary["data"], workDir + "/out/repaired-corimp.hdf5");
  const std::string actorFile = (run / "actor_final.h5").string();
  const LoadedPolicy actor = loadPolicyFile(actorFile);
  checkPolicyFitsEnv(actor, actorFile, "hopper", 11, 3);
  EXPECT_EQ(actor.info.training_step, 300);
  const std::unique_ptr<MujocoEnv> env = makeEnv("hopper");
  EXPECT_NEAR(evaluatePolicy(*env, *actor.policy, 2, 3).mean_return, last.eval_return,
              1e-4 * (1.0 + std::abs(last.eval_return)));
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_train_launch");
  if (argc < 2) {
    std::fprintf(stderr, "usage: test_train_launch WORK_DIR\n");
    return 2;
  }
  corimp::workDir = argv[1];
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
