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

#include "corimp/stream/message_source.h"

namespace rosbag {
class Bag;
class View;
class MessageInstance;
}  // namespace rosbag

namespace corimp {

/// \brief Streams the messages of selected topics of one bag in record-time order.
class BagReader : public MessageSource {
 public:
  /// Reads the bag's header and index section; throws Error naming the file (and `rosbag reindex`
  /// for a bag that was not closed or is truncated).
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::string& path() const override { return path_; }
  const std::vector<BagConnection>& connections() const override { return connections_; }
  std::int64_t beginTime() const override { return beginTime_; }
  std::int64_t endTime() const override { return endTime_; }
  /// non-empty if the bag is read through rosbag::View (its index in memory): why
  std::string viewReason() const override { return viewReason_; }

  /// at most: the chunks' counts
  std::int64_t select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) override;
  bool next(BagMessage& message) override;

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
