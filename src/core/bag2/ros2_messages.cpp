#include "corimp/bag2/ros2_messages.h"

#include "corimp/bag2/cdr_reader.h"

namespace corimp::bag2 {

void decodeJointState(const std::uint8_t* data, std::uint32_t size, Ros2JointState& out) {
  CdrReader in(data, size);
  out.stamp.sec = in.i32();
  out.stamp.nanosec = in.u32();
  in.string(out.frame_id);
  in.strings(out.name);
  in.doubles(out.position);
  in.doubles(out.velocity);
  in.doubles(out.effort);
}

double decodeFloat64(const std::uint8_t* data, std::uint32_t size) { return CdrReader(data, size).f64(); }

bool decodeBool(const std::uint8_t* data, std::uint32_t size) { return CdrReader(data, size).u8() != 0; }

void decodeFloat64MultiArray(const std::uint8_t* data, std::uint32_t size, Ros2Float64MultiArray& out) {
  CdrReader in(data, size);
  const std::uint32_t dims = in.u32();
  if (dims > in.left() / 12) throw CdrError("a layout of " + std::to_string(dims) + " dimensions");
  out.dim.resize(dims);
  for (Ros2ArrayDimension& dim : out.dim) {
    in.string(dim.label);
    dim.size = in.u32();
    dim.stride = in.u32();
  }
  out.data_offset = in.u32();
  in.doubles(out.data);
}

void decodeStepOutcome(const std::uint8_t* data, std::uint32_t size, Ros2StepOutcome& out) {
  CdrReader in(data, size);
  out.stamp.sec = in.i32();
  out.stamp.nanosec = in.u32();
  in.string(out.frame_id);
  out.reward = in.f64();
  out.terminated = in.u8() != 0;
  out.truncated = in.u8() != 0;
}

}  // namespace corimp::bag2
