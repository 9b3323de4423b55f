#include "corimp/ros/agent_training_node.h"

#include <algorithm>
#include <cstdio>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/sim/make_env.h"

namespace corimp {

AgentTrainingNode::AgentTrainingNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh), job_(nh, "agent") {}

// Every setting of forEachAgentTrainingOption under its param name; defaults are the settings
// structs' own, so they are train_agent's too.
bool AgentTrainingNode::loadParams(ParamReader& params) {
  AgentTrainingSettings& s = settings_;
  TrainingLoopConfig& loop = s.loop;
  forEachAgentTrainingOption(
      s, [&params](const AgentTrainingOption& option, auto& field) { params.read(option.param, field); });
  job_.start(params);
  params.rejectUnknown();
  loop.command = "train_agent_node " + params.summary();

  const std::vector<std::string>& algorithms = agentAlgorithms();
  if (std::find(algorithms.begin(), algorithms.end(), s.algo) == algorithms.end())
    return job_.fail("param 'algo' is '" + s.algo + "', expected td3bc, iql or sac");
  if (s.algo != "sac" && s.data.empty())
    return job_.fail("param 'data' is not set (" + s.algo + " trains offline from a D4RL-format HDF5 file)");
  if (loop.out_dir.empty()) return job_.fail("param 'out_dir' is not set (the run directory)");
  parseMissingAs(s.missing_as, "param 'missing_as'");  // AgentTraining parses it again when it reads the data
  job_.message().algorithm = s.algo;
  job_.message().total_steps = loop.total_steps;
  checkAgentTrainingSettings(s);  // AgentTraining checks again, but here a bad value fails before any wait for data
  return true;
}

bool AgentTrainingNode::initialize() {
  try {
    ParamReader params(pnh_);
    if (!loadParams(params)) return false;
    try {
      evalEnv_ = makeEnv(settings_.loop.env_name);
      if (settings_.algo == "sac") trainEnv_ = makeEnv(settings_.loop.env_name);
    } catch (const std::exception& e) {
      return job_.fail(std::string("param 'env': ") + e.what());
    }
    if (settings_.algo != "sac" && !job_.waitForFile("data", settings_.data)) return false;
    settings_.loop.progress.report = [this](const TrainingLoopProgress& progress) { onProgress(progress); };
    settings_.loop.progress.stop = &TrainingJob::stopRequested;
    training_ = std::make_unique<AgentTraining>(settings_, *evalEnv_, trainEnv_.get());
  } catch (const std::exception& e) {
    return job_.fail(e.what());
  }
  ROS_INFO("%s: %s %s for %ld steps into %s; %s", pnh_.getNamespace().c_str(), settings_.algo.c_str(),
           settings_.loop.env_name.c_str(), long(settings_.loop.total_steps), settings_.loop.out_dir.c_str(),
           training_->description().c_str());
  return true;
}

void AgentTrainingNode::onProgress(const TrainingLoopProgress& progress) {
  using Event = TrainingLoopProgress::Event;
  TrainingProgress& msg = job_.message();
  msg.step = progress.step;
  msg.total_steps = progress.total_steps;
  msg.steps_per_second = progress.steps_per_second;
  msg.eta_seconds = progress.steps_per_second > 0.0
                        ? static_cast<double>(progress.total_steps - progress.step) / progress.steps_per_second
                        : -1.0;
  msg.loss_names.clear();
  msg.loss_values.clear();
  for (const auto& [name, value] : progress.metrics) {
    msg.loss_names.push_back(name);
    msg.loss_values.push_back(value);
  }
  if (progress.evaluation != nullptr) {
    const EvaluationResult& eval = *progress.evaluation;
    msg.evaluated = true;
    msg.eval_step = progress.evaluation_step;
    msg.eval_return = eval.mean_return;
    msg.eval_score = eval.has_normalized ? eval.mean_normalized : eval.mean_return;
  }
  msg.best_step = progress.best_step;
  msg.best_score = progress.best_step >= 0 ? progress.best_score : 0.0;
  // Finished and Stopped are reported by run(), once every output file is written.
  if (progress.event == Event::Started) job_.publish("started");
  if (progress.event == Event::Progress) job_.publish("progress");
  if (progress.event == Event::Evaluation) job_.publish("evaluation");
}

bool AgentTrainingNode::run() {
  const std::string ns = pnh_.getNamespace();
  const std::string& dir = settings_.loop.out_dir;
  try {
    const AgentTrainingResult result = training_->run();
    const TrainingSummary& summary = result.summary;
    char text[512];
    if (summary.stopped) {
      std::snprintf(text, sizeof text, "stopped at step %ld of %ld; %s/checkpoint.h5 written, resume: true continues",
                    long(summary.steps), long(settings_.loop.total_steps), dir.c_str());
      ROS_INFO("%s: %s", ns.c_str(), text);
      job_.finish("interrupted", text);
      return true;
    }
    if (result.summary_json.is_object()) {
      std::snprintf(text, sizeof text,
                    "%ld steps, final score %.1f (mean of the last %zu evaluations), best %.1f at "
                    "step %ld; %s/actor_final.h5 and summary.json written",
                    long(summary.steps), result.summary_json["final_score"].get<double>(),
                    result.summary_json["last_scores"].size(), summary.best_score, long(summary.best_step),
                    dir.c_str());
    } else {
      std::snprintf(text, sizeof text,
                    "%ld steps, last eval return %.1f, best %.1f at step %ld; %s/actor_final.h5 "
                    "written",
                    long(summary.steps), summary.last_evaluation.mean_return, summary.best_score,
                    long(summary.best_step), dir.c_str());
    }
    ROS_INFO("%s: %s", ns.c_str(), text);
    job_.finish("finished", text);
    return true;
  } catch (const std::exception& e) {
    return job_.fail(e.what());
  }
}

}  // namespace corimp
