#pragma once
// The message stream the rosbag converter consumes: one recorded file's messages of selected topics in
// record-time order, one chunk (or row) in memory at a time. ROS 1 bags (corimp_ros' BagReader) and
// ROS 2 bags (corimp/bag2: MCAP and sqlite3, CDR payloads) both feed it, so the converter's handlers do
// not know which kind of bag a message came from.

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace corimp {

/// \brief One topic's connection (ROS 1) or channel (ROS 2) in a bag.
struct BagConnection {
  std::uint32_t id = 0;
  std::string topic;
  std::string datatype;           ///< "sensor_msgs/JointState" (ROS 1), "sensor_msgs/msg/JointState" (ROS 2)
  std::string md5sum;             ///< ROS 1 only: the message definition's checksum
  std::string encoding = "ros1";  ///< how `data` is serialised: "ros1" or "cdr"
};

/// \brief One message; `data` (its serialised bytes) is valid until the next MessageSource::next().
struct BagMessage {
  std::int64_t time = 0;  ///< record time, ns
  const BagConnection* connection = nullptr;
  const std::uint8_t* data = nullptr;
  std::uint32_t size = 0;
};

/// \brief Streams the messages of selected topics of one recorded file in record-time order.
class MessageSource {
 public:
  virtual ~MessageSource() = default;
  virtual const std::string& path() const = 0;
  virtual const std::vector<BagConnection>& connections() const = 0;
  /// record time of the first message (ns); INT64_MAX for an empty file
  virtual std::int64_t beginTime() const = 0;
  /// record time of the last message (ns); INT64_MIN for an empty file
  virtual std::int64_t endTime() const = 0;
  /// Restricts next() to `topics` with record times in [start, end]; returns how many messages that
  /// is at most. Call once, before next().
  virtual std::int64_t select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) = 0;
  /// the next selected message in time order (equal times in write order); false at the end
  virtual bool next(BagMessage& message) = 0;
  /// why the file is not streamed with flat memory (read through an index in memory), empty if it is
  virtual std::string viewReason() const { return {}; }
};

}  // namespace corimp
