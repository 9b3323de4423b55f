#pragma once
// Reads one rosbag2 sqlite3 file (.db3; rosbag2_storage_default_plugins' schema: tables `topics` (id,
// name, type, serialization_format, ...) and `messages` (id, topic_id, timestamp, data)) row by row in
// timestamp order, the database opened read-only and immutable: nothing is written beside the bag.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/stream/message_source.h"

struct sqlite3;
struct sqlite3_stmt;

namespace corimp::bag2 {

/// \brief Streams the messages of selected topics of one rosbag2 sqlite3 file in timestamp order.
class SqliteBagReader : public MessageSource {
 public:
  /// Opens the database and reads its topics and time span; throws Error naming the file.
  explicit SqliteBagReader(const std::string& path);
  ~SqliteBagReader() override;
  SqliteBagReader(const SqliteBagReader&) = delete;
  SqliteBagReader& operator=(const SqliteBagReader&) = delete;

  const std::string& path() const override { return path_; }
  const std::vector<BagConnection>& connections() const override { return connections_; }
  std::int64_t beginTime() const override { return beginTime_; }
  std::int64_t endTime() const override { return endTime_; }
  /// exact: the rows' count
  std::int64_t select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) override;
  bool next(BagMessage& message) override;

 private:
  void checkHeader() const;
  sqlite3_stmt* prepare(const std::string& sql) const;
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* rows_ = nullptr;
  std::vector<BagConnection> connections_;
  std::vector<std::pair<std::int64_t, size_t>> connectionOfTopic_;  ///< (topics.id, index in connections_)
  std::int64_t beginTime_ = INT64_MAX;
  std::int64_t endTime_ = INT64_MIN;
};

}  // namespace corimp::bag2
