#include "corimp/ros/training_job.h"

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/nn/kernel.h"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>

namespace corimp {
namespace {

volatile std::sig_atomic_t stopSignal = 0;

void onStopSignal(int signal) {
  stopSignal = 1;
  std::signal(signal, SIG_DFL);
}

// How long a writer node may take to register with the master after the launch started us both.
const ros::WallDuration kWriterStartGrace(15.0);

bool nodeRunning(const std::string& name) {
  std::vector<std::string> nodes;
  if (!ros::master::getNodes(nodes)) return true;  // master unreachable: no evidence the writer is gone
  return std::find(nodes.begin(), nodes.end(), name) != nodes.end();
}

}  // namespace

TrainingJob::TrainingJob(ros::NodeHandle nh, std::string task) : nh_(nh) {
  msg_.task = std::move(task);
  msg_.eta_seconds = -1.0;
  msg_.best_step = -1;
}

void TrainingJob::start(ParamReader& params) {
  ns_ = params.ns();
  std::string topic = "training_progress";
  msg_.job = ros::this_node::getName();
  params.read("job_name", msg_.job);
  params.read("progress_topic", topic);
  params.read("wait_for_data", waitForData_);
  params.read("wait_for_node", waitForNode_);
  if (!waitForNode_.empty()) {
    std::string why;  // resolve() would throw ros::InvalidNameException, which names no param
    if (!ros::names::validate(waitForNode_, why))
      throw Error("param 'wait_for_node' is '" + oneLine(waitForNode_) + "', not a node name: " + why);
    waitForNode_ = ros::names::resolve(waitForNode_);
  }
  // Latched: a monitor started after the job still sees where it is.
  publisher_ = nh_.advertise<TrainingProgress>(topic, 100, /*latch=*/true);
  ROS_INFO("%s: %s", ns_.c_str(), nn::kernelSummary().c_str());  // throws on a bad CORIMP_KERNEL
}

void TrainingJob::publish(const std::string& event) {
  msg_.header.stamp = ros::Time::now();
  msg_.event = event;
  publisher_.publish(msg_);
}

void TrainingJob::finish(const std::string& event, const std::string& text) {
  if (!publisher_) return;
  msg_.done = true;
  msg_.message = text;
  publish(event);
  // roscpp sends from its own thread: exiting right after publish() can lose the last message. A short
  // job can also end before a monitor that is already listening has connected to this new publisher,
  // so a finished or interrupted job gives it a second to do so (a failure at start exits at once).
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(1.0);
  while (event != "failed" && publisher_.getNumSubscribers() == 0 && ros::WallTime::now() < deadline)
    ros::WallDuration(0.02).sleep();
  if (publisher_.getNumSubscribers() > 0) ros::WallDuration(0.5).sleep();
}

bool TrainingJob::fail(const std::string& text) {
  ROS_FATAL("%s: %s", ns_.empty() ? ros::this_node::getName().c_str() : ns_.c_str(), oneLine(text).c_str());
  finish("failed", text);
  return false;
}

bool TrainingJob::waitForFile(const std::string& param, const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::exists(path)) return true;
  if (waitForData_ <= 0.0) return fail("param '" + param + "': " + path + " does not exist");
  ROS_INFO("%s: waiting up to %g s for %s%s", ns_.c_str(), waitForData_, path.c_str(),
           waitForNode_.empty() ? "" : (" from " + waitForNode_).c_str());
  const ros::WallTime start = ros::WallTime::now();
  const ros::WallTime deadline = start + ros::WallDuration(waitForData_);
  ros::WallTime nextNodeCheck = start;
  bool writerSeen = false;
  while (!fs::exists(path)) {
    const ros::WallTime now = ros::WallTime::now();
    if (stopRequested()) {
      finish("interrupted", "stopped while waiting for " + path);
      return false;
    }
    if (now > deadline) {
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%g", waitForData_);
      return fail("param '" + param + "': " + path + " did not appear within wait_for_data (" + seconds + " s)");
    }
    if (!waitForNode_.empty() && now >= nextNodeCheck) {
      nextNodeCheck = now + ros::WallDuration(0.5);
      const bool running = nodeRunning(waitForNode_);
      writerSeen = writerSeen || running;
      // The writer renames the file into place before it exits: look once more before giving up.
      if (!running && (writerSeen || now - start > kWriterStartGrace) && !fs::exists(path))
        return fail("param '" + param + "': node " + waitForNode_ + (writerSeen ? " exited" : " is not running") +
                    " and " + path + " does not exist");
    }
    ros::WallDuration(0.1).sleep();
  }
  return true;
}

void TrainingJob::installStopHandlers() {
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
}

bool TrainingJob::stopRequested() { return stopSignal != 0 || !ros::ok(); }

}  // namespace corimp
