// experiment_node: run_experiment as a ROS node, progress on a topic (launch/experiment.launch).
#include "corimp/ros/experiment_node.h"
#include "corimp/ros/training_job.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "experiment_node", ros::init_options::NoSigintHandler);
  corimp::TrainingJob::installStopHandlers();  // Ctrl-C stops the steps; trainings write their checkpoints
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::ExperimentNode node(nh, pnh);
  if (!node.initialize()) return 1;
  return node.run() ? 0 : 1;
}
