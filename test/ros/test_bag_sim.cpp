// A bag that `rosbag record` made of sim_node (bag_sim.test) converts, and its transitions are the
// sim's own rollout: states exactly (header stamps are the sim's step times; where the recorder
// dropped a message the hold keeps the step before), actions from the JointState effort exactly, and
// actions from the Float64 command topics (record time, when the recorder saw them; converted with
// config/converter.yaml) at most two steps early.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/ros/bag_converter.h"
#include "corimp/sim/collect_dataset.h"
#include "corimp/sim/make_env.h"
#include "corimp/sim/scripted_gait.h"

namespace corimp {
namespace {

std::string g_bag;  // from the launch file

/// \brief The sim's rollout as sim_node runs it with config/sim.yaml: actuated joints' states, actions.
struct Rollout {
  std::vector<VectorF> qpos, qvel, action, torque;
};

/// sim_node's run with the config the launch file gives it (config/sim.yaml), replayed offline
Rollout rollOut(int steps) {
  const YAML::Node sim = YAML::LoadFile(CORIMP_SOURCE_DIR "/config/sim.yaml");
  const auto value = [&](const char* key, double fallback) { return sim[key] ? sim[key].as<double>() : fallback; };
  EXPECT_EQ(sim["env"].as<std::string>("halfcheetah"), "halfcheetah") << "the converter configs are HalfCheetah's";
  EXPECT_EQ(sim["policy"].as<std::string>("scripted"), "scripted") << "this rollout replays the scripted gait";
  const auto seed = static_cast<std::uint64_t>(value("seed", 0));
  auto env = makeEnv("halfcheetah");
  const GaitSettings settings{value("gait_frequency", 1.5), value("gait_amplitude", 0.8), value("gait_noise", 0.05)};
  ScriptedGait gait(env->observationDim(), env->actionDim(), env->dt(), settings, seed);
  gait.seedNoise(policyNoiseSeed(seed));  // sim_node seeds its actor and its resets as make_dataset does
  env->reset(episodeResetSeed(seed, 0));
  // the actuated joints' entries of sim_node's JointState, in action order
  std::vector<JointLayout> actuated(env->actionDim());
  for (const JointLayout& joint : env->joints())
    if (joint.actuator >= 0) actuated[joint.actuator] = joint;
  Rollout rollout;
  StepResult result;
  for (int k = 0; k < steps; ++k) {
    const VectorF action = gait.act(VectorF(), ActionMode::Stochastic);  // step k acts at sim time (k + 1) dt
    const int nu = env->actionDim();
    VectorF qpos(nu), qvel(nu), torque(nu);
    for (int i = 0; i < nu; ++i) {
      qpos[i] = static_cast<float>(env->qpos()[actuated[i].qpos_index]);
      qvel[i] = static_cast<float>(env->qvel()[actuated[i].qvel_index]);
      torque[i] = static_cast<float>(actuated[i].gear * std::clamp(static_cast<double>(action[i]), -1.0, 1.0));
    }
    rollout.qpos.push_back(qpos);
    rollout.qvel.push_back(qvel);
    rollout.action.push_back(action);
    rollout.torque.push_back(torque);
    env->step(action, result);
  }
  return rollout;
}

const char* kConfig = R"(
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]
rate: 20
time_source: header
stale_after: 0.075
)";

Transitions convert(const ConverterConfig& config, const std::string& output) {
  BagConverter converter(config, {g_bag});
  converter.convert(output);
  return readDataset(output);
}

/// The sim steps whose joint state the bag holds: sim_node stamps step k with (k + 1) dt. The
/// recorder misses the first steps while it subscribes, and drops a message when it falls behind.
std::vector<int> recordedSteps(double dt) {
  rosbag::Bag bag(g_bag, rosbag::bagmode::Read);
  std::vector<int> steps;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/joint_states")))
    if (auto state = m.instantiate<sensor_msgs::JointState>())
      steps.push_back(static_cast<int>(std::lround(state->header.stamp.toSec() / dt)) - 1);
  return steps;
}

/// the step a zero-order hold sees at grid step `step`: the last recorded one at or before it
int heldStep(const std::vector<int>& recorded, int step) {
  return *(std::upper_bound(recorded.begin(), recorded.end(), step) - 1);
}

TEST(BagSim, RecordedSimConvertsToItsOwnRollout) {
  // rosbag record writes <bag>.active and renames it to <bag> once it has closed the bag, seconds from
  // now (10 s of sim time at 2x real time). A bag of an earlier run is removed first: one that ended
  // moments ago, cut short when that run's test finished, would otherwise pass for this run's.
  std::filesystem::remove(g_bag);
  const auto bag_closed = [&] { return std::filesystem::exists(g_bag); };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!bag_closed() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(bag_closed()) << g_bag << " was not recorded";

  const std::string dir = std::filesystem::path(g_bag).parent_path().string();
  const Transitions effort =
      convert(parseConverterConfig(std::string(kConfig) + "actions: {source: joint_state_effort}\n", "effort config"),
              dir + "/effort.hdf5");
  // the shipped template, which is written for these bags
  const Transitions commands =
      convert(loadConverterConfig(CORIMP_SOURCE_DIR "/config/converter.yaml"), dir + "/commands.hdf5");
  const Rollout rollout = rollOut(400);
  const std::vector<int> recorded = recordedSteps(0.05);
  ASSERT_FALSE(recorded.empty());
  const int k0 = recorded.front();  // the grid starts at the first joint state

  // 10 s of sim time at 20 Hz, less what the recorder missed while it subscribed
  ASSERT_GT(effort.rows(), 150);
  ASSERT_EQ(commands.rows(), effort.rows());
  EXPECT_EQ(effort.metadata.at("dropped_samples"), "0");
  EXPECT_EQ(effort.timeouts.cast<int>().sum(), 1);  // the end of the recording

  Eigen::Index exact_commands = 0, missing_commands = 0, stale_rows = 0;
  for (Eigen::Index r = 0; r < effort.rows(); ++r) {
    const int k = k0 + static_cast<int>(r);
    const int held = heldStep(recorded, k), next_held = heldStep(recorded, k + 1);
    ASSERT_EQ(effort.qpos.row(r), rollout.qpos[held].transpose()) << "row " << r;
    ASSERT_EQ(effort.qvel.row(r), rollout.qvel[held].transpose()) << "row " << r;
    ASSERT_EQ(effort.next_observations.row(r).head(6), rollout.qpos[next_held].transpose()) << "row " << r;
    ASSERT_EQ(effort.actions.row(r), rollout.torque[held].transpose()) << "row " << r;
    ASSERT_EQ(commands.observations.row(r), effort.observations.row(r));
    // A command's record time is the recorder's /clock when it arrived: that step or, if the clock
    // messages came after it, an earlier one. ZOH then samples step k's command or a later one's. A
    // command topic the recorder subscribed to late is missing (mask 0) until its first message; after that, a
    // row is missing only where the recorder, on a loaded machine, took no command for longer than stale_after
    // (all joints of the row at once: the whole recorder stalled, not one joint's value misread).
    bool rowStale = false;
    for (Eigen::Index j = 0; j < commands.actionDim(); ++j) {
      if (!commands.action_mask(r, j)) {
        if (r > 0 && commands.action_mask(r - 1, j)) rowStale = true;
        ++missing_commands;
        continue;
      }
      const float value = commands.actions(r, j);
      const bool exact = value == rollout.action[k][j];
      const bool close = value == rollout.action[k + 1][j] || value == rollout.action[k + 2][j];
      EXPECT_TRUE(exact || close) << "row " << r << " joint " << j << ": " << value;
      exact_commands += exact;
    }
    if (rowStale) {
      EXPECT_EQ(commands.action_mask.row(r).cast<int>().sum(), 0) << "row " << r << ": some joints stale, not all";
      ++stale_rows;
    }
  }
  EXPECT_LE(stale_rows, 3) << "rows whose commands went stale after the first: more than a stall or two";
  const Eigen::Index observed = commands.rows() * commands.actionDim() - missing_commands;
  EXPECT_LT(missing_commands, 20 * commands.actionDim());  // the recorder's first second at most
  EXPECT_GE(exact_commands, observed / 2);                 // how many come one step early depends on the load
  std::printf(
      "bag_sim: %ld rows from step %d, %zu joint states recorded; commands: %ld exact, %ld one or two "
      "steps ahead, %ld missing (%ld rows stale after the first)\n",
      long(effort.rows()), k0, recorded.size(), long(exact_commands), long(observed - exact_commands),
      long(missing_commands), long(stale_rows));
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  // the bag path; rostest also passes __name:= and __log:= remappings
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] != '-' && std::string(argv[i]).find(":=") == std::string::npos) corimp::g_bag = argv[i];
  return RUN_ALL_TESTS();
}
