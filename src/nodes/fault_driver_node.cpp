// fault_driver_node: a rollout's commands and joint states at the control rate, with the live fault
// campaign's faults injected (see config/fault_driver.yaml).
#include "corimp/ros/fault_driver.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "fault_driver");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::FaultDriver driver(nh, pnh);
  if (!driver.initialize()) return 1;
  driver.run();
  return 0;
}
