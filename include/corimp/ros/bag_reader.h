#pragma once
// Reads one ROS bag (format 2.0) in record-time order holding one chunk at a time, so memory does
// not grow with the bag. rosbag::Bag::open instead loads an index entry for every message (about
// 60 bytes each: hundreds of MB for a multi-GB bag). Bags whose chunks overlap in time (written out
// of order), bz2-compressed, encrypted or of format 1.2 are read through rosbag::View instead, which
// orders them via that index.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace rosbag {
class Bag;
class View;
class MessageInstance;
}  // namespace rosbag

namespace corimp {

/// \brief One topic's connection in a bag.
struct BagConnection {
  std::uint32_t id = 0;
  std::string topic;
  std::string datatype;
  std::string md5sum;
};

/// \brief One message; `data` (its serialised bytes) is valid until the next BagReader::next().
struct BagMessage {
  std::int64_t time = 0;  ///< record time, ns
  const BagConnection* connection = nullptr;
  const std::uint8_t* data = nullptr;
  std::uint32_t size = 0;
};

/// \brief Streams the messages of selected topics of one bag in record-time order.
class BagReader {
 public:
  /// Reads the bag's header and index section; throws Error naming the file (and `rosbag reindex`
  /// for a bag that was not closed or is truncated).
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<BagConnection>& connections() const { return connections_; }
  /// record time of the first message (ns); INT64_MAX for an empty bag
  std::int64_t beginTime() const { return beginTime_; }
  /// record time of the last message (ns); INT64_MIN for an empty bag
  std::int64_t endTime() const { return endTime_; }
  /// true if the bag is read through rosbag::View (its index in memory), and why
  bool usesRosbagView() const { return !viewReason_.empty(); }
  const std::string& viewReason() const { return viewReason_; }

  /// Restricts next() to `topics` with record times in [start, end]; returns how many messages that
  /// is at most (the chunks' counts). Call once, before next().
  std::int64_t select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end);
  /// the next selected message in time order; false at the end
  bool next(BagMessage& message);

 private:
  struct Chunk {
    std::uint64_t position = 0;
    std::int64_t start_time = 0, end_time = 0;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> counts;  ///< (connection, messages)
  };
  struct Entry {
    std::int64_t time;
    std::uint32_t connection;
    std::uint32_t offset;  ///< of the data in chunkData_
    std::uint32_t size;
  };

  void readIndex();
  bool loadNextChunk();
  bool nextFromView(BagMessage& message);
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t fileSize_ = 0;
  std::vector<BagConnection> connections_;
  std::vector<int> connectionIndex_;  ///< connection id -> index in connections_, -1 if unknown
  std::vector<Chunk> chunks_;
  std::int64_t beginTime_ = INT64_MAX;
  std::int64_t endTime_ = INT64_MIN;

  std::vector<bool> wanted_;  ///< by connection id
  std::int64_t start_ = 0, end_ = INT64_MAX;
  size_t nextChunk_ = 0;
  std::vector<std::uint8_t> compressed_, chunkData_;
  std::vector<Entry> entries_;
  size_t nextEntry_ = 0;

  std::string viewReason_;
  std::unique_ptr<rosbag::Bag> bag_;
  std::unique_ptr<rosbag::View> view_;
  struct ViewCursor;
  std::unique_ptr<ViewCursor> cursor_;
  std::vector<std::uint8_t> viewData_;
};

}  // namespace corimp
