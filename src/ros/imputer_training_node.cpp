#include "corimp/ros/imputer_training_node.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/text.h"
#include "corimp/impute/imputer_training.h"

namespace corimp {
ImputerTrainingNode::ImputerTrainingNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), job_(nh, "imputer") {}

// The imputer settings are forEachImputerOption's params, with ImputerSettings' defaults (the paper's),
// so they are impute_dataset's too; the others are named as impute_dataset's flags with '_' for '-'.
bool ImputerTrainingNode::loadParams(ParamReader& params) {
  params.read("data", data_);
  std::string missingAs = "none";
  params.read("missing_as", missingAs);
  params.read("method", method_);
  params.read("model_file", modelFile_);
  params.read("repaired_file", repairedFile_);
  params.read("context", contextKind_);
  params.read("joint_names", jointNames_);
  forEachImputerOption(settings_,
                       [&params](const ImputerOption& option, auto& field) { params.read(option.param, field); });
  params.read("gzip", gzip_);
  job_.start(params);
  params.rejectUnknown();

  if (data_.empty()) return job_.fail("param 'data' is not set (the dataset with dropped actions to fit on)");
  if (modelFile_.empty()) return job_.fail("param 'model_file' is not set (where to save the fitted imputer)");
  if (gzip_ < 0 || gzip_ > 9) return job_.fail("param 'gzip' is " + std::to_string(gzip_) + ", expected 0..9");
  const std::vector<std::string>& methods = imputerMethods();
  if (std::find(methods.begin(), methods.end(), method_) == methods.end())
    return job_.fail("param 'method' " + settingRuleBreak(SettingRule::OneOf, method_, methods));
  const std::vector<std::string>& kinds = imputationContextKinds();
  if (std::find(kinds.begin(), kinds.end(), contextKind_) == kinds.end())
    return job_.fail("param 'context' " + settingRuleBreak(SettingRule::OneOf, contextKind_, kinds));
  missingAs_ = parseMissingAs(missingAs, "param 'missing_as'");
  try {
    checkImputerSettings(settings_);
  } catch (const Error& e) {
    return job_.fail(e.what());
  }
  const bool learned = method_ == "corimp" || method_ == "corimp_ctx" || method_ == "corimp_seq";
  job_.message().algorithm = method_;
  job_.message().total_steps = learned ? settings_.max_epochs : 1;
  progress_.report = [this](const EpochProgress& progress) { onEpoch(progress); };
  progress_.stop = &TrainingJob::stopRequested;
  return true;
}

bool ImputerTrainingNode::initialize() {
  try {
    ParamReader params(pnh_);
    if (!loadParams(params)) return false;
    if (!job_.waitForFile("data", data_)) return false;
    dataset_ = readDataset(data_, missingAs_);
    if (!jointNames_.empty() && static_cast<Eigen::Index>(jointNames_.size()) != dataset_.actionDim())
      return job_.fail("param 'joint_names' has " + std::to_string(jointNames_.size()) + " names, " + data_ + " has " +
                       std::to_string(dataset_.actionDim()) + " action dims");
    context_ = imputationContext(dataset_, contextKind_);
  } catch (const std::exception& e) {
    return job_.fail(e.what());
  }
  const long missing = static_cast<long>((dataset_.action_mask.array() == 0).count());
  ROS_INFO("%s: fitting %s on %s (%ld rows, %ld missing action entries, context %s) into %s",
           pnh_.getNamespace().c_str(), method_.c_str(), data_.c_str(), long(dataset_.rows()), missing,
           contextKind_.c_str(), modelFile_.c_str());
  return true;
}

void ImputerTrainingNode::onEpoch(const EpochProgress& progress) {
  TrainingProgress& msg = job_.message();
  const double seconds = (ros::WallTime::now() - start_).toSec();
  msg.step = progress.epoch;
  msg.total_steps = progress.max_epochs;
  msg.steps_per_second = seconds > 0.0 ? progress.epoch / seconds : 0.0;
  msg.eta_seconds = msg.steps_per_second > 0.0 ? (progress.max_epochs - progress.epoch) / msg.steps_per_second : -1.0;
  msg.loss_names = {"train_loss", "validation_loss"};
  msg.loss_values = {progress.train_loss, progress.validation_loss};
  msg.best_score = progress.best_validation_loss;
  msg.best_step = progress.best_epoch;
  job_.publish("epoch");
}

bool ImputerTrainingNode::run() {
  const std::string ns = pnh_.getNamespace();
  try {
    start_ = ros::WallTime::now();
    job_.publish("started");
    ImputerSettings settings = settingsForContext(settings_, contextKind_);
    settings.bounds = datasetActionBounds(dataset_, settings.action_low, settings.action_high);
    std::unique_ptr<Imputer> imputer = makeImputer(method_, settings);
    imputer->fit(dataset_.actions, dataset_.action_mask, context_, episodesOf(dataset_), progress_);
    if (TrainingJob::stopRequested()) {
      const std::string text = "stopped at epoch " + std::to_string(job_.message().step) + "; nothing written";
      ROS_INFO("%s: %s", ns.c_str(), text.c_str());
      job_.finish("interrupted", text);
      return true;
    }
    // Like train_agent's run directory, the output directories are made here (train.launch's out_dir).
    for (const std::string& file : {modelFile_, repairedFile_}) {
      const std::filesystem::path parent = std::filesystem::path(file).parent_path();
      if (!file.empty() && !parent.empty()) std::filesystem::create_directories(parent);
    }
    Metadata provenance = imputerProvenance(data_, contextKind_, dataset_.metadata);
    if (!jointNames_.empty()) provenance["joint_names"] = joined(jointNames_);  // imputer_node checks them
    saveImputer(*imputer, modelFile_, provenance);
    std::string text = "model " + modelFile_;
    if (!repairedFile_.empty()) {
      writeDataset(repairedFile_, repairedDataset(dataset_, *imputer, context_, data_), {gzip_, 0});
      text += ", repaired dataset " + repairedFile_;
    }
    char seconds[64];
    std::snprintf(seconds, sizeof seconds, " written after %.1f s", (ros::WallTime::now() - start_).toSec());
    text += seconds;
    if (job_.message().step == 0) job_.message().step = job_.message().total_steps;  // fitted without epochs
    ROS_INFO("%s: %s", ns.c_str(), text.c_str());
    job_.finish("finished", text);
    return true;
  } catch (const std::exception& e) {
    return job_.fail(e.what());
  }
}

}  // namespace corimp
