#include "corimp/ros/sim_bridge.h"

#include <corimp/StepOutcome.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/nn/kernel.h"
#include "corimp/rl/policy_file.h"
#include "corimp/sim/collect_dataset.h"
#include "corimp/sim/make_env.h"

namespace corimp {

SimBridge::SimBridge(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void SimBridge::loadParams(ParamReader& params) {
  params.read("env", envName_);
  params.read("policy", policy_);
  mode_ =
      params.choice<ActionMode>("action_mode", "stochastic",
                                {{"stochastic", ActionMode::Stochastic}, {"deterministic", ActionMode::Deterministic}});
  params.read("seed", seed_);
  params.read("real_time_factor", realTimeFactor_);
  params.read("publish_clock", publishClock_);
  params.read("steps", steps_);
  params.read("episodes", episodes_);
  params.read("wait_for_subscribers", waitForSubscribers_);
  params.read("linger", linger_);
  params.read("queue_size", queueSize_);
  params.read("joint_state_topic", jointStateTopic_);
  params.read("command_topics", commandTopics_);
  params.read("outcome_topic", outcomeTopic_);
  params.read("gait_frequency", gait_.frequency);
  params.read("gait_amplitude", gait_.amplitude);
  params.read("gait_noise", gait_.noise);
  params.rejectUnknown();

  if (realTimeFactor_ < 0.0 || steps_ < 0 || episodes_ < 0 || gait_.noise < 0.0 || waitForSubscribers_ < 0.0 ||
      linger_ < 0.0 || queueSize_ < 0) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "params real_time_factor (%g), steps (%d), episodes (%d), gait_noise (%g), "
                  "wait_for_subscribers (%g), linger (%g) and queue_size (%d) must not be negative",
                  realTimeFactor_, steps_, episodes_, gait_.noise, waitForSubscribers_, linger_, queueSize_);
    throw Error(text);
  }
}

void SimBridge::makeEnvAndActor() {
  try {
    env_ = makeEnv(envName_);
  } catch (const std::exception& e) {
    throw Error(std::string("param 'env': ") + e.what());
  }
  if (policy_ == "scripted") {
    actor_ = std::make_unique<ScriptedGait>(env_->observationDim(), env_->actionDim(), env_->dt(), gait_, seed_);
  } else {
    try {
      LoadedPolicy loaded = loadPolicyFile(policy_);
      checkPolicyFitsEnv(loaded, policy_, envName_, env_->observationDim(), env_->actionDim());
      actor_ = std::move(loaded.policy);
    } catch (const std::exception& e) {
      throw Error(std::string("param 'policy': ") + e.what());
    }
  }
  actor_->seedNoise(policyNoiseSeed(seed_));  // as collectRollouts seeds it
}

bool SimBridge::initialize() {
  const std::string ns = pnh_.getNamespace();
  const bool loaded = loadParamsOrFatal(pnh_, [&](ParamReader& params) {
    loadParams(params);
    ROS_INFO("%s: %s", ns.c_str(), nn::kernelSummary().c_str());  // throws on a bad CORIMP_KERNEL
    makeEnvAndActor();
    joints_ = env_->actuatedJoints();
    // JointState carries every hinge and slide joint, the root's too, so that a subscriber can rebuild the
    // env's observation (Gym's: the positions of all but rootx, then all velocities).
    layout_ = env_->joints();
    if (commandTopics_.empty())
      for (const std::string& joint : joints_) commandTopics_.push_back(joint + "_effort_controller/command");
    if (commandTopics_.size() != joints_.size())
      throw Error("param 'command_topics' has " + std::to_string(commandTopics_.size()) + " topics, env " + envName_ +
                  " has " + std::to_string(joints_.size()) + " actuated joints");
  });
  if (!loaded) return false;
  dtNs_ = std::llround(env_->dt() * 1e9);
  if (publishClock_) clockPub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", queueSize_);
  jointStatePub_ = nh_.advertise<sensor_msgs::JointState>(jointStateTopic_, queueSize_);
  for (const std::string& topic : commandTopics_)
    commandPubs_.push_back(nh_.advertise<std_msgs::Float64>(topic, queueSize_));
  outcomePub_ = nh_.advertise<StepOutcome>(outcomeTopic_, queueSize_);
  for (const JointLayout& joint : layout_) jointStateMsg_.name.push_back(joint.name);
  jointStateMsg_.position.assign(layout_.size(), 0.0);
  jointStateMsg_.velocity.assign(layout_.size(), 0.0);
  jointStateMsg_.effort.assign(layout_.size(), 0.0);
  const bool scripted = policy_ == "scripted";
  ROS_INFO("%s: %s (%s) at %g Hz x %g real time, policy %s (%s), seed %llu", ns.c_str(), envName_.c_str(),
           joined(joints_).c_str(), 1.0 / env_->dt(), realTimeFactor_, policy_.c_str(),
           scripted                          ? "built-in gait"
           : mode_ == ActionMode::Stochastic ? "stochastic"
                                             : "deterministic",
           static_cast<unsigned long long>(seed_));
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
  const double limit = env_->task().action_limit;
  jointStateMsg_.header.stamp = stamp;
  for (std::size_t s = 0; s < layout_.size(); ++s) {
    const JointLayout& joint = layout_[s];
    jointStateMsg_.position[s] = qpos[joint.qpos_index];
    jointStateMsg_.velocity[s] = qvel[joint.qvel_index];
    jointStateMsg_.effort[s] =
        joint.actuator < 0 || !action
            ? 0.0
            : joint.gear * std::clamp(static_cast<double>((*action)[joint.actuator]), -limit, limit);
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
  std::int64_t episode = 0;
  VectorF observation = env_->reset(episodeResetSeed(seed_, episode));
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
    const VectorF& action = actor_->act(observation, mode_);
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
      observation = env_->reset(episodeResetSeed(seed_, ++episode));
    } else {
      observation = result.observation;
    }
  }
  // Published is not yet delivered: stay connected while subscribers (rosbag record) catch up.
  if (linger_ > 0.0 && ros::ok()) ros::WallDuration(linger_).sleep();
}

}  // namespace corimp
