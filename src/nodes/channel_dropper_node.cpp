// channel_dropper_node: drops effort channels per a MissingSpec and publishes the truth (config/dropper.yaml).
#include "corimp/ros/channel_dropper.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "channel_dropper");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::ChannelDropper dropper(nh, pnh);
  if (!dropper.initialize()) return 1;
  ros::spin();
  return 0;
}
