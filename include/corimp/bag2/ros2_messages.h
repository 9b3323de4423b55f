#pragma once
// The ROS 2 message types the converter reads, decoded from CDR into plain structs (no ROS 2 needed),
// field for field as their .msg files define them. Decoding into the same struct again reuses its
// storage, so a stream of messages allocates nothing once its arrays have grown.

#include <cstdint>
#include <string>
#include <vector>

namespace corimp::bag2 {

/// \brief builtin_interfaces/msg/Time
struct Ros2Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};

/// \brief sensor_msgs/msg/JointState
struct Ros2JointState {
  Ros2Time stamp;
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

/// \brief std_msgs/msg/MultiArrayDimension
struct Ros2ArrayDimension {
  std::string label;
  std::uint32_t size = 0;
  std::uint32_t stride = 0;
};

/// \brief std_msgs/msg/Float64MultiArray
struct Ros2Float64MultiArray {
  std::vector<Ros2ArrayDimension> dim;
  std::uint32_t data_offset = 0;
  std::vector<double> data;
};

/// \brief corimp/msg/StepOutcome (msg/StepOutcome.msg): what sim_node's env returned for one step
struct Ros2StepOutcome {
  Ros2Time stamp;
  std::string frame_id;
  double reward = 0.0;
  bool terminated = false, truncated = false;
};

// Each throws CdrError (cdr_reader.h) saying what is wrong with the payload.
void decodeJointState(const std::uint8_t* data, std::uint32_t size, Ros2JointState& out);
double decodeFloat64(const std::uint8_t* data, std::uint32_t size);
bool decodeBool(const std::uint8_t* data, std::uint32_t size);
void decodeFloat64MultiArray(const std::uint8_t* data, std::uint32_t size, Ros2Float64MultiArray& out);
void decodeStepOutcome(const std::uint8_t* data, std::uint32_t size, Ros2StepOutcome& out);

}  // namespace corimp::bag2
