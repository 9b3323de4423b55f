#include "corimp/ros/sim_bridge.h"

#include <corimp/StepOutcome.h>

#include <algorithm>
#include <cmath>

#include "corimp/nn/kernel.h"
#include "corimp/rl/policy_file.h"
#include "corimp/sim/collect_dataset.h"
#include "corimp/sim/make_env.h"

namespace corimp {

SimBridge::SimBridge(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool SimBridge::loadParams() {
  pnh_.param("env", envName_, std::string("halfcheetah"));
  pnh_.param("policy", policy_, std::string("scripted"));
  pnh_.param("action_mode", actionMode_, std::string("stochastic"));
  pnh_.param("seed", seed_, 0);
  pnh_.param("real_time_factor", realTimeFactor_, 1.0);
  pnh_.param("publish_clock", publishClock_, false);
  pnh_.param("steps", steps_, 0);
  pnh_.param("episodes", episodes_, 0);
  pnh_.param("wait_for_subscribers", waitForSubscribers_, 0.0);
  pnh_.param("linger", linger_, 0.0);
  pnh_.param("queue_size", queueSize_, 10);
  pnh_.param("joint_state_topic", jointStateTopic_, std::string("joint_states"));
  pnh_.param("command_topics", commandTopics_, std::vector<std::string>());
  pnh_.param("outcome_topic", outcomeTopic_, std::string("step_outcome"));
  pnh_.param("gait_frequency", gaitFrequency_, 1.5);
  pnh_.param("gait_amplitude", gaitAmplitude_, 0.8);
  pnh_.param("gait_noise", gaitNoise_, 0.05);

  const std::string ns = pnh_.getNamespace();
  if (actionMode_ != "stochastic" && actionMode_ != "deterministic") {
    ROS_FATAL("%s: param 'action_mode' is '%s', expected 'stochastic' or 'deterministic'", ns.c_str(),
              actionMode_.c_str());
    return false;
  }
  mode_ = actionMode_ == "stochastic" ? ActionMode::Stochastic : ActionMode::Deterministic;
  if (realTimeFactor_ < 0.0 || steps_ < 0 || episodes_ < 0 || gaitNoise_ < 0.0 || waitForSubscribers_ < 0.0 ||
      linger_ < 0.0 || queueSize_ < 0) {
    ROS_FATAL("%s: params real_time_factor (%g), steps (%d), episodes (%d), gait_noise (%g), wait_for_subscribers "
              "(%g), linger (%g) and queue_size (%d) must not be negative", ns.c_str(), realTimeFactor_, steps_,
              episodes_, gaitNoise_, waitForSubscribers_, linger_, queueSize_);
    return false;
  }
  return true;
}

bool SimBridge::initialize() {
  if (!loadParams()) return false;
  const std::string ns = pnh_.getNamespace();
  try {
    ROS_INFO("%s: %s", ns.c_str(), nn::kernelSummary().c_str());
  } catch (const std::exception& e) {  // a bad CORIMP_KERNEL
    ROS_FATAL("%s: %s", ns.c_str(), e.what());
    return false;
  }
  try {
    env_ = makeEnv(envName_);
  } catch (const std::exception& e) {
    ROS_FATAL("%s: param 'env': %s", ns.c_str(), e.what());
    return false;
  }
  if (policy_ != "scripted") {
    try {
      LoadedPolicy loaded = loadPolicyFile(policy_);
      checkPolicyFitsEnv(loaded, policy_, envName_, env_->observationDim(), env_->actionDim());
      policyFile_ = std::move(loaded.policy);
      policyFile_->seedNoise(policyNoiseSeed(static_cast<std::uint64_t>(seed_)));
    } catch (const std::exception& e) {
      ROS_FATAL("%s: param 'policy': %s", ns.c_str(), e.what());
      return false;
    }
  }
  const mjModel& m = env_->model();
  std::vector<int> actuatorOf(static_cast<std::size_t>(m.njnt), -1);
  for (int i = 0; i < m.nu; ++i) {
    const int joint = m.actuator_trnid[2 * i];
    joints_.push_back(mj_id2name(&m, mjOBJ_JOINT, joint));
    actuatorOf[joint] = i;
  }
  // JointState carries every hinge and slide joint, the root's too, so that a subscriber can rebuild the
  // env's observation (Gym's: the positions of all but rootx, then all velocities).
  for (int joint = 0; joint < m.njnt; ++joint) {
    if (m.jnt_type[joint] != mjJNT_HINGE && m.jnt_type[joint] != mjJNT_SLIDE) continue;
    jointStateMsg_.name.push_back(mj_id2name(&m, mjOBJ_JOINT, joint));
    qposIndex_.push_back(m.jnt_qposadr[joint]);
    dofIndex_.push_back(m.jnt_dofadr[joint]);
    actuatorIndex_.push_back(actuatorOf[joint]);
    gear_.push_back(actuatorOf[joint] >= 0 ? m.actuator_gear[6 * actuatorOf[joint]] : 0.0);
  }
  if (commandTopics_.empty())
    for (const std::string& joint : joints_) commandTopics_.push_back(joint + "_effort_controller/command");
  if (commandTopics_.size() != joints_.size()) {
    ROS_FATAL("%s: param 'command_topics' has %zu topics, env %s has %zu actuated joints", ns.c_str(),
              commandTopics_.size(), envName_.c_str(), joints_.size());
    return false;
  }
  gait_ = std::make_unique<ScriptedGait>(env_->actionDim(), gaitFrequency_, gaitAmplitude_, gaitNoise_,
                                         static_cast<std::uint64_t>(seed_));
  dtNs_ = std::llround(env_->dt() * 1e9);
  if (publishClock_) clockPub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", queueSize_);
  jointStatePub_ = nh_.advertise<sensor_msgs::JointState>(jointStateTopic_, queueSize_);
  for (const std::string& topic : commandTopics_)
    commandPubs_.push_back(nh_.advertise<std_msgs::Float64>(topic, queueSize_));
  outcomePub_ = nh_.advertise<StepOutcome>(outcomeTopic_, queueSize_);
  jointStateMsg_.position.assign(qposIndex_.size(), 0.0);
  jointStateMsg_.velocity.assign(qposIndex_.size(), 0.0);
  jointStateMsg_.effort.assign(qposIndex_.size(), 0.0);
  std::string names;
  for (const std::string& joint : joints_) names += (names.empty() ? "" : ",") + joint;
  ROS_INFO("%s: %s (%s) at %g Hz x %g real time, policy %s (%s), seed %d", ns.c_str(), envName_.c_str(),
           names.c_str(), 1.0 / env_->dt(), realTimeFactor_, policy_.c_str(),
           policyFile_ ? actionMode_.c_str() : "built-in gait", seed_);
  return true;
}

ros::Time SimBridge::tickTime(std::int64_t tick) const {
  ros::Time time;
  time.fromNSec(static_cast<std::uint64_t>((tick + 1) * dtNs_));  // /clock must not start at 0 ("no time yet")
  return time;
}

bool SimBridge::waitForSubscribers() {
  // what a dataset needs (the commands' values are in the JointState efforts too)
  std::vector<ros::Publisher*> publishers{&jointStatePub_, &outcomePub_};
  if (publishClock_) publishers.push_back(&clockPub_);
  const auto missing = [&]() -> ros::Publisher* {
    for (ros::Publisher* publisher : publishers)
      if (publisher->getNumSubscribers() == 0) return publisher;
    return nullptr;
  };
  // The start time goes out on /clock meanwhile: a recorder under use_sim_time waits for it.
  rosgraph_msgs::Clock clock;
  clock.clock = tickTime(0);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(waitForSubscribers_);
  for (;;) {
    if (publishClock_) clockPub_.publish(clock);
    if (!missing() || !ros::ok() || ros::WallTime::now() > deadline) break;
    ros::WallDuration(0.05).sleep();
  }
  if (const ros::Publisher* publisher = missing()) {
    if (ros::ok())
      ROS_FATAL("%s: no subscriber on %s after wait_for_subscribers (%g s)", pnh_.getNamespace().c_str(),
                publisher->getTopic().c_str(), waitForSubscribers_);
    return false;
  }
  // Connected is not yet listening: give the subscribers' spinners a moment, still on the start time.
  for (int i = 0; i < 10 && ros::ok(); ++i) {
    if (publishClock_) clockPub_.publish(clock);
    ros::WallDuration(0.05).sleep();
  }
  return ros::ok();
}

void SimBridge::publishTick(std::int64_t tick, const VectorF* action) {
  const ros::Time stamp = publishClock_ ? tickTime(tick) : ros::Time::now();
  if (publishClock_) {
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    clockPub_.publish(clock);
  }
  // The state the action was chosen in goes out before the commands, as a robot's controller reads its
  // state before it commands: whoever sees a step's commands has seen that step's state (imputer_node's
  // context; one step stale, the state says little about the action).
  const auto qpos = env_->qpos();
  const auto qvel = env_->qvel();
  jointStateMsg_.header.stamp = stamp;
  for (std::size_t s = 0; s < qposIndex_.size(); ++s) {
    jointStateMsg_.position[s] = qpos[qposIndex_[s]];
    jointStateMsg_.velocity[s] = qvel[dofIndex_[s]];
    const int a = actuatorIndex_[s];
    jointStateMsg_.effort[s] =
        a < 0 || !action ? 0.0 : gear_[s] * std::clamp(static_cast<double>((*action)[a]), -1.0, 1.0);
  }
  jointStatePub_.publish(jointStateMsg_);
  if (!action) return;
  std_msgs::Float64 command;
  for (std::size_t j = 0; j < commandPubs_.size(); ++j) {
    command.data = (*action)[static_cast<Eigen::Index>(j)];
    commandPubs_[j].publish(command);
  }
}

void SimBridge::run() {
  if (waitForSubscribers_ > 0.0 && !waitForSubscribers()) return;
  const double dt = env_->dt();
  const auto seed = static_cast<std::uint64_t>(seed_);
  std::int64_t episode = 0;
  VectorF observation = env_->reset(episodeResetSeed(seed, episode));
  StepResult result;
  StepOutcome outcome;
  std::int64_t tick = 0;
  const ros::WallTime start = ros::WallTime::now();
  // paces tick n to real_time_factor x real time
  const auto pace = [&](std::int64_t n) {
    if (realTimeFactor_ <= 0.0) return;
    const ros::WallTime due = start + ros::WallDuration((n + 1) * dt / realTimeFactor_);
    const ros::WallDuration wait = due - ros::WallTime::now();
    if (wait > ros::WallDuration(0)) wait.sleep();
  };
  for (int k = 0; ros::ok() && (steps_ == 0 || k < steps_) && (episodes_ == 0 || episode < episodes_); ++k) {
    const VectorF& action = policyFile_ ? policyFile_->act(observation, mode_) : gait_->act((tick + 1) * dt);
    publishTick(tick, &action);
    pace(tick++);
    env_->step(action, result);
    outcome.header.stamp = publishClock_ ? tickTime(tick) : ros::Time::now();
    outcome.reward = result.reward;
    outcome.terminated = result.terminated;
    outcome.truncated = result.truncated;
    outcomePub_.publish(outcome);
    if (result.terminated || result.truncated) {
      publishTick(tick, nullptr);  // the state the episode ended in: the last transition's next state
      pace(tick++);
      observation = env_->reset(episodeResetSeed(seed, ++episode));
    } else {
      observation = result.observation;
    }
  }
  // Published is not yet delivered: stay connected while subscribers (rosbag record) catch up.
  if (linger_ > 0.0 && ros::ok()) ros::WallDuration(linger_).sleep();
}

}  // namespace corimp
