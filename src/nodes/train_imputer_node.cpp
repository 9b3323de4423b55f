// train_imputer_node: fits an imputer for imputer_node, progress on a topic (config/train.yaml, launch/train.launch).
#include "corimp/ros/imputer_training_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "train_imputer_node", ros::init_options::NoSigintHandler);
  corimp::TrainingJob::installStopHandlers();  // Ctrl-C ends the fit after the current epoch
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::ImputerTrainingNode node(nh, pnh);
  if (!node.initialize()) return corimp::TrainingJob::stopRequested() ? 0 : 1;
  return node.run() ? 0 : 1;
}
