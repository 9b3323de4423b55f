// Node processes at start-up. Bad params fail at start: an unknown model file, an empty topic list,
// joints that do not match the model (count or recorded names), a bad missing pattern, an unknown env,
// a policy file that does not fit the env, a misspelt param, a value of the wrong type or an unknown mode,
// a context_mode whose context width is not the model's, max_std for a model without standard deviations. Each node
// process is started here with its params on the test's master and must print one FATAL line and exit non-zero. And
// sim_node drives the env with a policy file (a small actor saved by the test) and exits 0 after `steps`.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <sensor_msgs/JointState.h>

#include <atomic>

#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/mean_imputer.h"
#include "corimp/rl/policy_file.h"
#include "corimp/rl/tanh_gaussian_actor.h"

namespace corimp {
namespace {

struct NodeRun {
  int exitCode = -1;
  std::vector<std::string> fatalLines;
  std::string output;
};

// Runs `binary` as node `name` (its private params are /<name>/...) and collects its FATAL lines.
NodeRun runNode(const std::string& binary, const std::string& name) {
  NodeRun run;
  const std::string command = binary + " __name:=" + name + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char line[4096];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    run.output += line;
    if (std::string(line).find("FATAL") != std::string::npos) run.fatalLines.push_back(line);
  }
  const int status = pclose(pipe);
  run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::filesystem::path scratchDir() {
  const auto dir = std::filesystem::temp_directory_path() / ("corimp_test_bad_params_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// A small untrained SAC actor for an env with these dims.
std::string policyFile(int observationDim, int actionDim) {
  TanhGaussianActor actor(observationDim, actionDim, {32, 32}, 5);
  PolicyInfo info;
  info.algorithm = "sac";
  info.env = "halfcheetah";
  const std::string path = (scratchDir() / ("policy_" + std::to_string(observationDim) + ".h5")).string();
  savePolicyFile(path, actor, info);
  return path;
}

std::string meanModel() {
  const auto dir = scratchDir();
  MeanImputer imputer;
  imputer.fit(MatrixF::Zero(2, 3), ActionMask::Ones(2, 3), MatrixF(2, 0));
  const std::string path = (dir / "mean.h5").string();
  saveImputer(imputer, path, {{"joint_names", "j0,j1,j2"}});
  return path;
}

// An untrained-quality corimp_ctx (one epoch) on 3 joints taking `columns` context columns.
std::string contextModel(int columns) {
  ImputerSettings options;
  options.max_epochs = 1;
  options.patience = 1;
  options.context_hidden = 8;
  ContextCorimpImputer imputer(contextCorimpConfig(options));
  ActionMask mask = ActionMask::Ones(64, 3);
  for (Eigen::Index i = 0; i < 64; i += 2) mask(i, 2) = 0;
  imputer.fit(MatrixF::Random(64, 3) * 0.5f, mask, MatrixF::Random(64, columns));
  const std::string path = (scratchDir() / ("ctx_" + std::to_string(columns) + ".h5")).string();
  saveImputer(imputer, path, {{"context", columns == 6 ? "state" : "transition"}});
  return path;
}

void expectFatal(const std::string& binary, const std::string& name, const std::string& mentions) {
  const NodeRun run = runNode(binary, name);
  EXPECT_NE(run.exitCode, 0) << name << ":\n" << run.output;
  ASSERT_EQ(run.fatalLines.size(), 1u) << name << ":\n" << run.output;
  EXPECT_NE(run.fatalLines[0].find(mentions), std::string::npos) << run.fatalLines[0];
}

const std::vector<std::string> kJoints = {"j0", "j1", "j2"};
const std::vector<std::string> kTopics = {"in/j0", "in/j1", "in/j2"};

TEST(BadParams, ImputerNodeUnknownModelFile) {
  ros::param::set("/bad_model/model_file", std::string("/nonexistent/model.h5"));
  ros::param::set("/bad_model/joints", kJoints);
  ros::param::set("/bad_model/effort_topics", kTopics);
  expectFatal(CORIMP_IMPUTER_NODE, "bad_model", "/nonexistent/model.h5");
}

TEST(BadParams, ImputerNodeMissingModelParam) {
  ros::param::set("/no_model/joints", kJoints);
  ros::param::set("/no_model/effort_topics", kTopics);
  expectFatal(CORIMP_IMPUTER_NODE, "no_model", "model_file");
}

TEST(BadParams, ImputerNodeEmptyTopicList) {
  ros::param::set("/no_topics/model_file", meanModel());
  ros::param::set("/no_topics/joints", kJoints);
  ros::param::set("/no_topics/effort_topics", std::vector<std::string>());
  expectFatal(CORIMP_IMPUTER_NODE, "no_topics", "effort_topics");
}

TEST(BadParams, ImputerNodeJointNamesDoNotMatchTheModel) {
  ros::param::set("/wrong_names/model_file", meanModel());
  ros::param::set("/wrong_names/joints", std::vector<std::string>{"j0", "jX", "j2"});
  ros::param::set("/wrong_names/effort_topics", kTopics);
  expectFatal(CORIMP_IMPUTER_NODE, "wrong_names", "does not match");
}

TEST(BadParams, ImputerNodeJointCountDoesNotMatchTheModel) {
  MeanImputer imputer;  // no joint_names attribute: only the count can be checked
  imputer.fit(MatrixF::Zero(2, 3), ActionMask::Ones(2, 3), MatrixF(2, 0));
  const std::string path = std::filesystem::path(meanModel()).parent_path() / "mean_unnamed.h5";
  saveImputer(imputer, path);
  ros::param::set("/wrong_count/model_file", path);
  ros::param::set("/wrong_count/joints", std::vector<std::string>{"j0", "j1", "j2", "j3"});
  ros::param::set("/wrong_count/effort_topics", std::vector<std::string>{"a", "b", "c", "d"});
  expectFatal(CORIMP_IMPUTER_NODE, "wrong_count", "4 joints");
}

TEST(BadParams, DropperUnknownPattern) {
  ros::param::set("/bad_pattern/joints", kJoints);
  ros::param::set("/bad_pattern/input_topics", kTopics);
  ros::param::set("/bad_pattern/pattern", std::string("zigzag"));
  expectFatal(CORIMP_DROPPER_NODE, "bad_pattern", "zigzag");
}

TEST(BadParams, SimUnknownEnv) {
  ros::param::set("/bad_env/env", std::string("ant"));
  expectFatal(CORIMP_SIM_NODE, "bad_env", "ant");
}

TEST(BadParams, SimPolicyThatDoesNotFitTheEnv) {
  const std::string path = policyFile(11, 3);  // Hopper's dims, HalfCheetah's env
  ros::param::set("/bad_policy/policy", path);
  expectFatal(CORIMP_SIM_NODE, "bad_policy", path);
}

// Every live node reads its params strictly (ParamReader): a misspelt key or a value of the wrong type is
// a FATAL line naming it, not a silent default.
TEST(BadParams, ImputerNodeUnknownParam) {
  ros::param::set("/typo_imputer/model_file", meanModel());
  ros::param::set("/typo_imputer/joints", kJoints);
  ros::param::set("/typo_imputer/effort_topics", kTopics);
  ros::param::set("/typo_imputer/stale_afterr", 0.01);
  expectFatal(CORIMP_IMPUTER_NODE, "typo_imputer", "param 'stale_afterr' is not a setting of this node");
}

TEST(BadParams, ImputerNodeParamOfTheWrongType) {
  ros::param::set("/typed_imputer/model_file", meanModel());
  ros::param::set("/typed_imputer/joints", kJoints);
  ros::param::set("/typed_imputer/effort_topics", kTopics);
  ros::param::set("/typed_imputer/rate", std::string("fast"));
  expectFatal(CORIMP_IMPUTER_NODE, "typed_imputer", "param 'rate' is not a number");
}

TEST(BadParams, ImputerNodeUnknownInputType) {
  ros::param::set("/bad_input/model_file", meanModel());
  ros::param::set("/bad_input/joints", kJoints);
  ros::param::set("/bad_input/input_type", std::string("udp"));
  expectFatal(CORIMP_IMPUTER_NODE, "bad_input",
              "param 'input_type' is 'udp', expected one of float64, float64_multi_array, joint_state");
}

TEST(BadParams, ImputerNodeUnknownContextMode) {
  ros::param::set("/bad_mode/model_file", meanModel());
  ros::param::set("/bad_mode/joints", kJoints);
  ros::param::set("/bad_mode/effort_topics", kTopics);
  ros::param::set("/bad_mode/context_mode", std::string("delay"));
  expectFatal(CORIMP_IMPUTER_NODE, "bad_mode",
              "param 'context_mode' is 'delay', expected one of model, causal, delayed");
}

TEST(BadParams, ImputerNodeUnknownHighStdFallback) {
  ros::param::set("/bad_fallback/model_file", meanModel());
  ros::param::set("/bad_fallback/joints", kJoints);
  ros::param::set("/bad_fallback/effort_topics", kTopics);
  ros::param::set("/bad_fallback/high_std_fallback", std::string("nan"));
  expectFatal(CORIMP_IMPUTER_NODE, "bad_fallback", "param 'high_std_fallback' is 'nan', expected one of hold, zero");
}

// The state from context_joints j0..j2 is 6 columns (positions, velocities); causal takes 6, delayed 12.
void setContextParams(const std::string& node, const std::string& model, const std::string& mode) {
  ros::param::set("/" + node + "/model_file", model);
  ros::param::set("/" + node + "/joints", kJoints);
  ros::param::set("/" + node + "/effort_topics", kTopics);
  ros::param::set("/" + node + "/context_topic", std::string("joint_states"));
  ros::param::set("/" + node + "/context_mode", mode);
}

TEST(BadParams, ImputerNodeDelayedModeWithAStateModel) {
  setContextParams("delayed_state_model", contextModel(6), "delayed");
  expectFatal(CORIMP_IMPUTER_NODE, "delayed_state_model", "That is a state model (s_t): set context_mode causal");
}

TEST(BadParams, ImputerNodeCausalModeWithATransitionModel) {
  setContextParams("causal_transition_model", contextModel(12), "causal");
  expectFatal(CORIMP_IMPUTER_NODE, "causal_transition_model",
              "That is a transition model (s_t, s_{t+1}): set "
              "context_mode delayed");
}

TEST(BadParams, ImputerNodeDelayedModeWithAModelWithoutContext) {
  setContextParams("delayed_mean_model", meanModel(), "delayed");
  expectFatal(CORIMP_IMPUTER_NODE, "delayed_mean_model", "needs a model that sees the transition");
}

TEST(BadParams, ImputerNodeDelayedModeWithoutContextTopic) {
  ros::param::set("/delayed_no_topic/model_file", meanModel());
  ros::param::set("/delayed_no_topic/joints", kJoints);
  ros::param::set("/delayed_no_topic/effort_topics", kTopics);
  ros::param::set("/delayed_no_topic/context_mode", std::string("delayed"));
  expectFatal(CORIMP_IMPUTER_NODE, "delayed_no_topic", "needs 'context_topic'");
}

TEST(BadParams, ImputerNodeMaxStdForAModelWithoutStd) {
  ros::param::set("/max_std_mean/model_file", meanModel());
  ros::param::set("/max_std_mean/joints", kJoints);
  ros::param::set("/max_std_mean/effort_topics", kTopics);
  ros::param::set("/max_std_mean/max_std", 0.1);
  expectFatal(CORIMP_IMPUTER_NODE, "max_std_mean", "max_std is set, but model 'mean' gives no standard deviations");
}

TEST(BadParams, DropperUnknownParam) {
  ros::param::set("/typo_dropper/joints", kJoints);
  ros::param::set("/typo_dropper/input_topics", kTopics);
  ros::param::set("/typo_dropper/dim_lists", std::vector<int>{0});
  expectFatal(CORIMP_DROPPER_NODE, "typo_dropper", "param 'dim_lists' is not a setting of this node");
}

TEST(BadParams, SimUnknownParam) {
  ros::param::set("/typo_sim/seeds", 3);
  expectFatal(CORIMP_SIM_NODE, "typo_sim", "param 'seeds' is not a setting of this node");
}

TEST(BadParams, MonitorUnknownParam) {
  ros::param::set("/typo_monitor/joints", kJoints);
  ros::param::set("/typo_monitor/match_windows", 0.02);
  expectFatal(CORIMP_MONITOR_NODE, "typo_monitor", "param 'match_windows' is not a setting of this node");
}

// The README's promise for every node: a misspelt param is a FATAL line naming it (the training nodes too).
TEST(BadParams, TrainImputerNodeUnknownParam) {
  ros::param::set("/typo_train_imputer/data", "some.hdf5");
  ros::param::set("/typo_train_imputer/max_epoch", 3);
  expectFatal(CORIMP_TRAIN_IMPUTER_NODE, "typo_train_imputer", "param 'max_epoch' is not a setting of this node");
}

TEST(BadParams, ExperimentNodeUnknownParam) {
  ros::param::set("/typo_experiment/config", "some.yaml");
  ros::param::set("/typo_experiment/out_dirs", "runs/x");
  expectFatal(CORIMP_EXPERIMENT_NODE, "typo_experiment", "param 'out_dirs' is not a setting of this node");
}

// seeds reaches the plan: a seed that is in no grid of the smoke preset (seeds [0]) stops the node
TEST(BadParams, ExperimentNodeSeedInNoGrid) {
  ros::param::set("/seed_experiment/config", std::string(CORIMP_SOURCE_DIR) + "/config/experiment_smoke.yaml");
  ros::param::set("/seed_experiment/out_dir", "/tmp/corimp_seed_experiment_never_written");
  ros::param::set("/seed_experiment/seeds", std::vector<int>{0, 7});
  expectFatal(CORIMP_EXPERIMENT_NODE, "seed_experiment", "seed 7 is in no grid");
}

TEST(BadParams, MonitorWithoutJoints) {
  ros::param::set("/no_joints_monitor/print_period", 1.0);
  expectFatal(CORIMP_MONITOR_NODE, "no_joints_monitor", "param 'joints' is empty");
}

TEST(SimNode, DrivesTheEnvWithAPolicyFile) {
  ros::NodeHandle nh;
  std::atomic<int> states{0};
  std::atomic<bool> finite{true};
  ros::Subscriber sub = nh.subscribe<sensor_msgs::JointState>("/policy_sim/joint_states", 100, [&](const auto& msg) {
    ++states;
    for (double e : msg->effort) finite = finite && std::isfinite(e) && std::abs(e) <= 120.0;
  });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ros::param::set("/policy_sim/policy", policyFile(17, 6));
  ros::param::set("/policy_sim/joint_state_topic", std::string("/policy_sim/joint_states"));
  ros::param::set("/policy_sim/steps", 300);
  ros::param::set("/policy_sim/real_time_factor", 10.0);  // 300 steps of 0.05 s in 1.5 s
  const NodeRun run = runNode(CORIMP_SIM_NODE, "policy_sim");
  spinner.stop();
  EXPECT_EQ(run.exitCode, 0) << run.output;
  EXPECT_TRUE(run.fatalLines.empty()) << run.output;
  EXPECT_GT(states.load(), 100) << "joint_states received while the node ran";
  EXPECT_TRUE(finite.load()) << "efforts must be finite and within gear x [-1, 1]";
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_bad_params");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
