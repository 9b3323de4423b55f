// repair_monitor: live RMSE of the repaired efforts against the dropper's truth (see launch/sim_demo.launch).
#include "corimp/ros/repair_monitor.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "repair_monitor");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  corimp::RepairMonitor monitor(nh, pnh);
  if (!monitor.initialize()) return 1;
  ros::spin();
  monitor.print();
  monitor.writeOutput();
  return 0;
}
