// train_agent_node: train_agent as a ROS node, progress on a topic (config/train.yaml, launch/train.launch).
#include "corimp/ros/agent_training_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "train_agent_node", ros::init_options::NoSigintHandler);
  corimp::TrainingJob::installStopHandlers();  // Ctrl-C stops between two steps, with a checkpoint
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::AgentTrainingNode node(nh, pnh);
  if (!node.initialize()) return corimp::TrainingJob::stopRequested() ? 0 : 1;
  return node.run() ? 0 : 1;
}
