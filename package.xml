<?xml version="1.0"?>
<package format="3">
  <name>corimp</name>
  <version>0.1.0</version>
  <description>
    Repairs robot action (actuator effort) data with dropped channels: a learned imputer (CORIMP and
    baselines) live on ROS topics and offline in D4RL-style HDF5 datasets, judged by offline RL in MuJoCo.
  </description>
  <maintainer email="dev@corimp.invalid">corimp developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>eigen</depend>
  <depend>hdf5</depend>
  <depend>mujoco</depend>
  <depend>openblas</depend>
  <depend>cli11</depend>
  <depend>nlohmann-json-dev</depend>
  <depend>yaml-cpp</depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-h5py</test_depend>
  <test_depend>python3-sklearn</test_depend>
  <test_depend>python3-torch</test_depend>
</package>
