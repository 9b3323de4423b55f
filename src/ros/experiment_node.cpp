#include "corimp/ros/experiment_node.h"

#include <filesystem>

#include "corimp/data/error.h"
#include "corimp/ros/training_job.h"
#include "corimp/sim/make_env.h"

namespace corimp {

ExperimentNode::ExperimentNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void ExperimentNode::loadParams(ParamReader& params) {
  std::string bin_dir = CORIMP_BIN_DIR;
  params.read("config", options_.config_path);
  params.read("out_dir", options_.out_dir);
  params.read("backend", options_.backend);
  params.read("jobs", options_.jobs);
  params.read("background", options_.background);
  params.read("resume", options_.resume);
  std::vector<int> seeds;
  params.read("seeds", seeds);
  params.read("bin_dir", bin_dir);
  params.read("progress_topic", topic_);
  params.read("progress_period", progressPeriod_);
  params.rejectUnknown();
  if (options_.config_path.empty()) throw Error(params.ns() + "/config: required (an experiment_*.yaml file)");
  if (options_.out_dir.empty()) throw Error(params.ns() + "/out_dir: required (the run folder)");
  if (!(progressPeriod_ > 0)) throw Error(params.ns() + "/progress_period: must be positive");
  for (int seed : seeds) {
    if (seed < 0) throw Error(params.ns() + "/seeds: " + std::to_string(seed) + " is negative");
    options_.seeds.push_back(static_cast<unsigned>(seed));
  }
  if (!std::filesystem::exists(options_.config_path)) throw Error(options_.config_path + ": no such experiment file");
  options_.tools.bin_dir = bin_dir;
  options_.tools.scripts_dir = std::string(CORIMP_SOURCE_DIR) + "/scripts";
  options_.tools.policies_dir = std::string(CORIMP_SOURCE_DIR) + "/policies";
  options_.runner_path = bin_dir + "/run_experiment";  // the steps run as run_experiment processes
  if (!std::filesystem::exists(options_.runner_path))
    throw Error(params.ns() + "/bin_dir: " + options_.runner_path + " does not exist (build run_experiment)");
  options_.source_dir = CORIMP_SOURCE_DIR;
  options_.envs = envActionDims();
}

bool ExperimentNode::initialize() {
  const bool loaded = loadParamsOrFatal(pnh_, [this](ParamReader& params) {
    loadParams(params);
    runner_ = std::make_unique<experiment::ExperimentRunner>(options_);
  });
  if (!loaded) return false;
  publisher_ = nh_.advertise<ExperimentProgress>(topic_, 100, /*latch=*/true);
  msg_.experiment = runner_->plan().name;
  msg_.out_dir = runner_->plan().out_dir;
  msg_.backend = options_.backend;
  return true;
}

void ExperimentNode::publish(const experiment::Progress& progress, const std::string& event) {
  msg_.header.stamp = ros::Time::now();
  msg_.event = event;
  msg_.message = progress.event;
  msg_.cells_total = progress.cells_total;
  msg_.cells_done = progress.cells_done;
  msg_.cells_failed = progress.cells_failed;
  msg_.steps_total = progress.steps_total;
  msg_.steps_done = progress.steps_done;
  msg_.steps_failed = progress.steps_failed;
  msg_.steps_running = progress.steps_running;
  msg_.elapsed_seconds = progress.elapsed_seconds;
  msg_.eta_seconds = progress.eta_seconds;
  msg_.done = progress.finished;
  publisher_.publish(msg_);
  lastPublish_ = ros::WallTime::now();
}

bool ExperimentNode::run() {
  bool started = false;
  int code = 1;
  try {
    ProgressHooks<experiment::Progress> hooks;
    hooks.report = [&](const experiment::Progress& progress) {
      std::string event = started ? "progress" : "started";
      started = true;
      if (!progress.event.empty() && !progress.finished) {
        event = progress.event.rfind("plan:", 0) == 0 ? "started" : "step";
        ROS_INFO("%s", progress.event.c_str());
      } else if (progress.finished) {
        event = TrainingJob::stopRequested()                  ? "interrupted"
                : progress.cells_done == progress.cells_total ? "finished"
                                                              : "failed";
      } else if ((ros::WallTime::now() - lastPublish_).toSec() < progressPeriod_) {
        return;
      }
      publish(progress, event);
    };
    hooks.stop = &TrainingJob::stopRequested;
    code = runner_->run(hooks);
  } catch (const std::exception& e) {
    experiment::Progress failed;
    failed.finished = true;
    failed.event = e.what();
    publish(failed, "failed");
    ROS_FATAL("%s: %s", pnh_.getNamespace().c_str(), e.what());
    ros::WallDuration(0.5).sleep();
    return false;
  }
  ros::WallDuration(0.5).sleep();  // let subscribers receive the last message
  if (code == 1)
    ROS_FATAL("%s: %s (see %s/results.csv)", pnh_.getNamespace().c_str(), "some cells failed",
              options_.out_dir.c_str());
  return code != 1;
}

}  // namespace corimp
