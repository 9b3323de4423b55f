#pragma once
// train_imputer_node: `impute_dataset --model-out` as a ROS node. It fits any imputer (CORIMP,
// corimp_ctx, mean, ...) on a dataset with dropped actions, saves the model file imputer_node loads
// and, if asked, the repaired dataset an agent trains on; progress goes out as corimp/TrainingProgress.

#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/transitions.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/imputer_training.h"
#include "corimp/ros/training_job.h"

namespace corimp {

/// \brief One imputer fit driven by ROS params, reporting every epoch on a topic.
///
/// Messages: started, one per training epoch of the learned methods (train and validation loss),
/// then finished (model_file and repaired_file written), interrupted (Ctrl-C: nothing written,
/// since an unfinished fit is not the model that was asked for) or failed.
class ImputerTrainingNode {
 public:
  ImputerTrainingNode(ros::NodeHandle nh, ros::NodeHandle pnh);

  /// Reads the params, waits for the dataset if asked to and reads it; returns false after one
  /// ROS_FATAL line if a param or the dataset is unusable.
  bool initialize();
  /// Fits and writes the outputs; returns false after one ROS_FATAL line if that fails.
  bool run();

  /// Reads every param (config/train.yaml) and checks them; false after one ROS_FATAL line (and a "failed"
  /// TrainingProgress) on a bad one. Reads no file: initialize() starts with it, and the ros_params fuzz
  /// target runs it without a master.
  bool loadParams(ParamReader& params);

 private:
  void onEpoch(const EpochProgress& progress);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  TrainingJob job_;

  // ---- params ----
  std::string data_;
  MissingAs missingAs_ = MissingAs::None;
  std::string method_ = "corimp";
  std::string modelFile_;
  std::string repairedFile_;
  std::string contextKind_ = "transition";
  std::vector<std::string> jointNames_;
  ImputerSettings settings_ = toolImputerSettings();
  int gzip_ = 0;

  FitProgress progress_;  ///< publishes every epoch, stops on Ctrl-C

  Transitions dataset_;
  MatrixF context_;
  ros::WallTime start_;
};

}  // namespace corimp
