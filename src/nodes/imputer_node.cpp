// imputer_node: repairs dropped effort channels live with a trained imputer (see config/imputer.yaml).
#include "corimp/ros/imputer_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "imputer_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::ImputerNode node(nh, pnh);
  if (!node.initialize()) return 1;
  ros::spin();
  return 0;
}
