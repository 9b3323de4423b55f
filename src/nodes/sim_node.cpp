// sim_node: a MuJoCo locomotion env publishing joint_states and effort commands (config/sim.yaml).
#include "corimp/ros/sim_bridge.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::SimBridge sim(nh, pnh);
  if (!sim.initialize()) return 1;
  sim.run();
  return 0;
}
