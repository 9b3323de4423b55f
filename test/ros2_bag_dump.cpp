// ros2_bag_dump BAG...: every message of every rosbag2 storage file, as corimp/bag2 reads it, one JSON line each
// (file, topic, type, time, the payload's hex, and the decoded fields of the types we decode), after one line
// per file (its topics and time span). test/check_ros2_bags.py compares this with python's own reading.
#include <cinttypes>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "corimp/bag2/mcap_reader.h"
#include "corimp/bag2/ros2_messages.h"
#include "corimp/bag2/rosbag2_folder.h"
#include "corimp/data/error.h"

namespace {

std::string hex(const std::uint8_t* data, std::uint32_t size) {
  static const char digits[] = "0123456789abcdef";
  std::string out;
  for (std::uint32_t i = 0; i < size; ++i) {
    out += digits[data[i] >> 4];
    out += digits[data[i] & 15];
  }
  return out;
}

nlohmann::json decoded(const std::string& type, const corimp::BagMessage& m) {
  using namespace corimp::bag2;
  if (type == "sensor_msgs/msg/JointState") {
    Ros2JointState s;
    decodeJointState(m.data, m.size, s);
    return {{"sec", s.stamp.sec},     {"nanosec", s.stamp.nanosec}, {"frame_id", s.frame_id}, {"name", s.name},
            {"position", s.position}, {"velocity", s.velocity},     {"effort", s.effort}};
  }
  if (type == "std_msgs/msg/Float64") return {{"data", decodeFloat64(m.data, m.size)}};
  if (type == "std_msgs/msg/Bool") return {{"data", decodeBool(m.data, m.size)}};
  if (type == "std_msgs/msg/Float64MultiArray") {
    Ros2Float64MultiArray a;
    decodeFloat64MultiArray(m.data, m.size, a);
    nlohmann::json dims = nlohmann::json::array();
    for (const Ros2ArrayDimension& d : a.dim)
      dims.push_back({{"label", d.label}, {"size", d.size}, {"stride", d.stride}});
    return {{"dim", dims}, {"data_offset", a.data_offset}, {"data", a.data}};
  }
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    for (int i = 1; i < argc; ++i) {
      for (auto& source : corimp::bag2::openRosbag2(argv[i])) {
        std::set<std::string> topics;
        nlohmann::json connections = nlohmann::json::array();
        for (const corimp::BagConnection& c : source->connections()) {
          topics.insert(c.topic);
          connections.push_back({{"topic", c.topic}, {"type", c.datatype}, {"encoding", c.encoding}});
        }
        const auto* mcap = dynamic_cast<const corimp::bag2::McapReader*>(source.get());
        const std::int64_t selected = source->select(topics, INT64_MIN, INT64_MAX);
        std::printf("%s\n", nlohmann::json({{"file", source->path()},
                                            {"connections", connections},
                                            {"begin", source->beginTime()},
                                            {"end", source->endTime()},
                                            {"selected", selected},
                                            {"scanned", mcap != nullptr && mcap->scanned()}})
                                .dump()
                                .c_str());
        corimp::BagMessage m;
        while (source->next(m)) {
          nlohmann::json line = {{"topic", m.connection->topic},
                                 {"time", m.time},
                                 {"data", hex(m.data, m.size)},
                                 {"value", decoded(m.connection->datatype, m)}};
          std::printf("%s\n", line.dump().c_str());
        }
      }
    }
  } catch (const corimp::Error& e) {
    std::fprintf(stderr, "ros2_bag_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
