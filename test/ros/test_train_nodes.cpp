// train_agent_node and train_imputer_node as processes on the test's master. Bad params fail at start
// with one FATAL line and a non-zero exit: a missing or late dataset, an unknown algorithm, env or
// method, dims that do not fit the env, a param of the wrong type or a misspelt one, a value its
// setting's rule refuses (before any wait for the dataset), a writer node that exits without writing.
// A Ctrl-C (SIGINT) stops the agent between two steps with a checkpoint, and resume continues from
// exactly that step; the imputer stops after its epoch and writes nothing.
// corimp_ctx is fitted on the state or on the transition, the models of imputer_node's two context modes.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "corimp/TrainingProgress.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/model_file.h"
#include "../test_fixtures.h"
#include "node_process.h"

namespace corimp {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("corimp_test_train_nodes_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string gappyFile() {
  static const std::string path = [] {
    const std::string p = (scratch() / "gappy.hdf5").string();
    writeDataset(p, test::gappyHopperDataset());
    return p;
  }();
  return path;
}

// Runs `binary` as node `name` with the params already set and expects one FATAL line naming `mentions`.
void expectFatal(const std::string& binary, const std::string& name, const std::string& mentions) {
  test::NodeProcess node(binary, name, (scratch() / (name + ".log")).string());
  ASSERT_TRUE(node.started()) << binary;
  const int exitCode = node.wait(30.0);
  EXPECT_NE(exitCode, 0) << name << ":\n" << node.output();
  EXPECT_NE(exitCode, test::NodeProcess::kTimedOut) << name << ":\n" << node.output();
  const std::vector<std::string> fatal = node.fatalLines();
  ASSERT_EQ(fatal.size(), 1u) << name << ":\n" << node.output();
  EXPECT_NE(fatal[0].find(mentions), std::string::npos) << fatal[0];
}

// A valid offline run for node `name`; each test then breaks one param.
void setAgentParams(const std::string& name) {
  const std::string ns = "/" + name + "/";
  ros::param::set(ns + "algo", std::string("td3bc"));
  ros::param::set(ns + "env", std::string("hopper"));
  ros::param::set(ns + "data", gappyFile());
  ros::param::set(ns + "out_dir", (scratch() / name).string());
  ros::param::set(ns + "steps", 50);
}

void setImputerParams(const std::string& name) {
  const std::string ns = "/" + name + "/";
  ros::param::set(ns + "data", gappyFile());
  ros::param::set(ns + "model_file", (scratch() / (name + ".h5")).string());
}

TEST(TrainAgentNode, MissingDatasetFile) {
  setAgentParams("agent_no_file");
  ros::param::set("/agent_no_file/data", std::string("/nonexistent/gappy.hdf5"));
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_no_file", "/nonexistent/gappy.hdf5 does not exist");
}

TEST(TrainAgentNode, UnknownAlgorithm) {
  setAgentParams("agent_ppo");
  ros::param::set("/agent_ppo/algo", std::string("ppo"));
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_ppo", "param 'algo' is 'ppo'");
}

TEST(TrainAgentNode, DatasetDimsDoNotMatchTheEnv) {
  setAgentParams("agent_cheetah");
  ros::param::set("/agent_cheetah/env", std::string("halfcheetah"));
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_cheetah", "11 x 3 wide, env halfcheetah has 17 x 6");
}

TEST(TrainAgentNode, UnknownEnv) {
  setAgentParams("agent_ant");
  ros::param::set("/agent_ant/env", std::string("ant"));
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_ant", "unknown name 'ant'");
}

TEST(TrainAgentNode, ParamOfTheWrongType) {
  setAgentParams("agent_steps_text");
  ros::param::set("/agent_steps_text/steps", std::string("many"));
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_steps_text", "param 'steps' is not an integer");
}

TEST(TrainAgentNode, MisspeltParam) {
  setAgentParams("agent_typo");
  ros::param::set("/agent_typo/eval_evry", 10);
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_typo", "param 'eval_evry' is not a setting");
}

TEST(TrainAgentNode, NonPositiveEvalPeriod) {
  setAgentParams("agent_eval_zero");
  ros::param::set("/agent_eval_zero/eval_every", 0);
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_eval_zero", "eval_every (--eval-every) must be positive, got 0");
}

// A value its setting's rule refuses fails at once, before the node waits for its dataset.
TEST(TrainAgentNode, ValueItsRuleRefuses) {
  setAgentParams("agent_expectile");
  ros::param::set("/agent_expectile/algo", std::string("iql"));
  ros::param::set("/agent_expectile/iql_expectile", 1.5);
  ros::param::set("/agent_expectile/data", (scratch() / "never.hdf5").string());
  ros::param::set("/agent_expectile/wait_for_data", 600.0);
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_expectile",
              "iql_expectile (--iql-expectile) must be a number in [0, 1], got 1.5");
}

TEST(TrainAgentNode, DatasetThatNeverAppears) {
  setAgentParams("agent_late");
  ros::param::set("/agent_late/data", (scratch() / "never.hdf5").string());
  ros::param::set("/agent_late/wait_for_data", 0.5);
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_late", "did not appear within wait_for_data (0.5 s)");
}

// The writer (an imputer node waiting 2 s for an input that never comes) exits with its own FATAL;
// the agent waiting for the writer's output notices at once instead of waiting out wait_for_data.
TEST(TrainAgentNode, WriterNodeExitsWithoutWritingTheDataset) {
  setImputerParams("slow_writer");
  ros::param::set("/slow_writer/data", (scratch() / "no_input.hdf5").string());
  ros::param::set("/slow_writer/wait_for_data", 2.0);
  ros::param::set("/slow_writer/repaired_file", (scratch() / "never_repaired.hdf5").string());
  test::NodeProcess writer(CORIMP_TRAIN_IMPUTER_NODE, "slow_writer", (scratch() / "slow_writer.log").string());
  setAgentParams("agent_orphan");
  ros::param::set("/agent_orphan/data", (scratch() / "never_repaired.hdf5").string());
  ros::param::set("/agent_orphan/wait_for_data", 60.0);
  ros::param::set("/agent_orphan/wait_for_node", std::string("/slow_writer"));
  const auto start = std::chrono::steady_clock::now();
  expectFatal(CORIMP_TRAIN_AGENT_NODE, "agent_orphan", "node /slow_writer exited");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
  EXPECT_EQ(writer.wait(10.0), 1) << writer.output();
}

TEST(TrainImputerNode, MissingDatasetFile) {
  setImputerParams("imputer_no_file");
  ros::param::set("/imputer_no_file/data", std::string("/nonexistent/gappy.hdf5"));
  expectFatal(CORIMP_TRAIN_IMPUTER_NODE, "imputer_no_file", "/nonexistent/gappy.hdf5 does not exist");
}

TEST(TrainImputerNode, UnknownMethod) {
  setImputerParams("imputer_magic");
  ros::param::set("/imputer_magic/method", std::string("magic"));
  expectFatal(CORIMP_TRAIN_IMPUTER_NODE, "imputer_magic", "param 'method' is 'magic'");
}

TEST(TrainImputerNode, UnknownContext) {
  setImputerParams("imputer_context");
  ros::param::set("/imputer_context/context", std::string("future"));
  expectFatal(CORIMP_TRAIN_IMPUTER_NODE, "imputer_context", "param 'context' is 'future'");
}

TEST(TrainImputerNode, SettingThatBreaksItsRule) {
  setImputerParams("imputer_view");
  ros::param::set("/imputer_view/time_view", std::string("sideways"));
  expectFatal(CORIMP_TRAIN_IMPUTER_NODE, "imputer_view",
              "time_view (--time-view) is 'sideways', expected one of both, past, next_step");
  setImputerParams("imputer_batch");
  ros::param::set("/imputer_batch/context_batch", -4);
  expectFatal(CORIMP_TRAIN_IMPUTER_NODE, "imputer_batch", "context_batch (--context-batch) must be positive, got -4");
}

TEST(TrainImputerNode, JointNamesThatDoNotFitTheDataset) {
  setImputerParams("imputer_joints");
  ros::param::set("/imputer_joints/joint_names", std::vector<std::string>{"thigh", "leg"});
  expectFatal(CORIMP_TRAIN_IMPUTER_NODE, "imputer_joints", "'joint_names' has 2 names");
}

// The two models imputer_node's context modes load: context state (causal) sees s, transition (delayed) (s, s').
TEST(TrainImputerNode, FitsCorimpCtxOnTheStateOrOnTheTransition) {
  const Eigen::Index stateDim = readDataset(gappyFile()).stateDim();
  for (const std::string context : {"state", "transition"}) {
    const std::string name = "imputer_ctx_" + context, ns = "/" + name + "/";
    setImputerParams(name);
    ros::param::set(ns + "method", std::string("corimp_ctx"));
    ros::param::set(ns + "context", context);
    ros::param::set(ns + "max_epochs", 2);
    ros::param::set(ns + "context_hidden", 16);
    test::NodeProcess node(CORIMP_TRAIN_IMPUTER_NODE, name, (scratch() / (name + ".log")).string());
    ASSERT_EQ(node.wait(60.0), 0) << node.output();
    const ModelState model = readModelFile((scratch() / (name + ".h5")).string());
    EXPECT_EQ(model.attribute("context"), context);
    EXPECT_EQ(model.number("context_dim"), static_cast<double>(context == "state" ? stateDim : 2 * stateDim));
  }
}

/// \brief The progress messages of one job, collected by the test's spinner.
struct ProgressLog {
  std::mutex mutex;
  std::vector<TrainingProgress> messages;
  void add(const TrainingProgress& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(msg);
  }
  /// waits until a message satisfies `ready`
  template <typename Ready>
  bool waitFor(Ready ready, double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (const TrainingProgress& msg : messages)
          if (ready(msg)) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  TrainingProgress last() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.empty() ? TrainingProgress() : messages.back();
  }
  TrainingProgress first() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.empty() ? TrainingProgress() : messages.front();
  }
};

// The node is started only after this test subscribed, but its first messages can go out before the
// connection is up; every check below uses messages sent once the run is under way.
TEST(TrainAgentNode, CtrlCWritesACheckpointThatResumeContinues) {
  ros::NodeHandle nh;
  const std::string topic = "/interrupt_test/progress";
  ProgressLog log;
  ros::Subscriber sub = nh.subscribe<TrainingProgress>(topic, 1000, [&](const auto& msg) { log.add(*msg); });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::string name = "agent_interrupted", ns = "/agent_interrupted/";
  setAgentParams(name);
  ros::param::set(ns + "steps", 1000000);
  ros::param::set(ns + "eval_every", 25);
  ros::param::set(ns + "eval_episodes", 1);
  ros::param::set(ns + "td3bc_batch", 64);  // a loaded test machine still gets to step 50 in seconds
  ros::param::set(ns + "checkpoint_every", 1000000);
  ros::param::set(ns + "progress_topic", topic);
  const fs::path dir = scratch() / name;
  std::int64_t stoppedAt = 0;
  {
    test::NodeProcess node(CORIMP_TRAIN_AGENT_NODE, name, (scratch() / (name + ".log")).string());
    ASSERT_TRUE(log.waitFor([](const auto& m) { return m.event == "evaluation" && m.step >= 50; }, 60.0))
        << node.output();
    node.signal(SIGINT);
    ASSERT_EQ(node.wait(20.0), 0) << node.output();
    ASSERT_TRUE(log.waitFor([](const auto& m) { return m.done; }, 5.0)) << node.output();
    const TrainingProgress last = log.last();
    EXPECT_EQ(last.event, "interrupted") << last.message;
    EXPECT_LT(last.step, 1000000);
    EXPECT_GE(last.step, 50);
    stoppedAt = last.step;
    EXPECT_TRUE(node.fatalLines().empty()) << node.output();
  }
  ASSERT_TRUE(fs::exists(dir / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(dir / "actor_final.h5")) << "an interrupted run has no final actor";
  EXPECT_EQ(readModelFile((dir / "checkpoint.h5").string()).attribute("loop/step"), std::to_string(stoppedAt));

  // Resume to 50 steps past the interruption: the run starts at the checkpoint and finishes there.
  {
    std::lock_guard<std::mutex> lock(log.mutex);
    log.messages.clear();
  }
  ros::param::set(ns + "resume", true);
  ros::param::set(ns + "steps", static_cast<int>(stoppedAt + 50));
  test::NodeProcess node(CORIMP_TRAIN_AGENT_NODE, name, (scratch() / (name + "_resumed.log")).string());
  ASSERT_EQ(node.wait(60.0), 0) << node.output();
  ASSERT_TRUE(log.waitFor([](const auto& m) { return m.done; }, 5.0)) << node.output();
  const TrainingProgress last = log.last();
  EXPECT_EQ(last.event, "finished") << last.message;
  EXPECT_EQ(last.step, stoppedAt + 50);
  EXPECT_NE(node.output().find("resumed " + (dir / "checkpoint.h5").string() + " at step " + std::to_string(stoppedAt)),
            std::string::npos)
      << node.output();
  EXPECT_TRUE(fs::exists(dir / "actor_final.h5"));
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  // The curve holds the evaluations from before the interruption and after it, in order.
  std::ifstream curve(dir / "curve.csv");
  std::string line, lastLine;
  int rows = 0;
  for (std::getline(curve, line); std::getline(curve, line); ++rows) lastLine = line;
  EXPECT_EQ(rows, static_cast<int>((stoppedAt + 50) / 25) + ((stoppedAt + 50) % 25 != 0));
  EXPECT_EQ(lastLine.substr(0, lastLine.find(',')), std::to_string(stoppedAt + 50));
}

TEST(TrainImputerNode, CtrlCStopsAfterTheEpochAndWritesNothing) {
  ros::NodeHandle nh;
  const std::string topic = "/imputer_interrupt_test/progress";
  ProgressLog log;
  ros::Subscriber sub = nh.subscribe<TrainingProgress>(topic, 1000, [&](const auto& msg) { log.add(*msg); });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::string name = "imputer_interrupted", ns = "/imputer_interrupted/";
  setImputerParams(name);
  ros::param::set(ns + "max_epochs", 100000);
  ros::param::set(ns + "patience", 100000);
  ros::param::set(ns + "hidden", 64);
  ros::param::set(ns + "progress_topic", topic);
  test::NodeProcess node(CORIMP_TRAIN_IMPUTER_NODE, name, (scratch() / (name + ".log")).string());
  ASSERT_TRUE(log.waitFor([](const auto& m) { return m.event == "epoch" && m.step >= 3; }, 60.0)) << node.output();
  node.signal(SIGINT);
  ASSERT_EQ(node.wait(20.0), 0) << node.output();
  ASSERT_TRUE(log.waitFor([](const auto& m) { return m.done; }, 5.0)) << node.output();
  EXPECT_EQ(log.last().event, "interrupted") << log.last().message;
  EXPECT_LT(log.last().step, 100000);
  EXPECT_FALSE(fs::exists(scratch() / (name + ".h5"))) << "an interrupted fit is not the model asked for";
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_train_nodes");
  ros::NodeHandle nh;
  const int result = RUN_ALL_TESTS();
  if (result == 0) std::filesystem::remove_all(corimp::scratch());  // node logs stay when something failed
  return result;
}
