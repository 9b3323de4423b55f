#pragma once
// Reads one MCAP file (foxglove's container, rosbag2's default storage since Iron) holding one chunk in
// memory at a time: with a summary section, the chunks are found through its Chunk Index records and
// counted through their Message Index records; without one (or without chunk indexes) a linear scan of
// the data section finds them, and the Channel records inside them. Chunks that overlap in time are
// merged, so messages come in log-time order however the writer laid them out.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "corimp/stream/message_source.h"

namespace corimp::bag2 {

/// \brief Streams the messages of selected topics of one MCAP file in log-time order.
class McapReader : public MessageSource {
 public:
  /// Reads the header, footer and summary (or scans the data section); throws Error naming the file.
  explicit McapReader(const std::string& path);
  ~McapReader() override;
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  const std::string& path() const override { return path_; }
  const std::vector<BagConnection>& connections() const override { return connections_; }
  std::int64_t beginTime() const override { return beginTime_; }
  std::int64_t endTime() const override { return endTime_; }
  std::int64_t select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) override;
  bool next(BagMessage& message) override;
  /// true if the chunks were found by a linear scan (no summary section, or one without chunk indexes)
  bool scanned() const { return scanned_; }

 private:
  /// a chunk record, or a run of message records outside chunks
  struct Span {
    std::uint64_t offset = 0;  ///< of the chunk record, or of the run's first record
    std::uint64_t length = 0;  ///< the run's bytes (unused for a chunk)
    std::int64_t start = 0, end = 0;
    bool chunk = true;
    bool counted = false;                                         ///< `counts` known
    std::vector<std::pair<std::uint16_t, std::uint64_t>> counts;  ///< (channel id, messages)
  };
  struct Entry {
    std::int64_t time;
    std::uint32_t connection;  ///< index in connections_
    std::uint32_t offset;      ///< of the data in Loaded::data
    std::uint32_t size;
  };
  struct Loaded {
    std::uint64_t offset = 0;  ///< of its span: equal times come in file order
    std::vector<std::uint8_t> data;
    std::vector<Entry> entries;
    size_t next = 0;
  };

  void readSummary(std::uint64_t summary_start, std::uint64_t footer_at);
  void scan();
  void countFromMessageIndex(Span& span, const std::vector<std::pair<std::uint16_t, std::uint64_t>>& offsets);
  /// reads a span's records into `into`; with `learn`, adds the channels it defines and counts its messages
  void load(Span& span, Loaded& into, bool learn);
  void parseRecords(Span& span, Loaded& into, bool learn);
  void addSchema(const std::uint8_t* content, std::uint64_t length);
  void addChannel(const std::uint8_t* content, std::uint64_t length);
  void readAt(std::uint64_t offset, std::uint64_t size, std::vector<std::uint8_t>& out) const;
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t fileSize_ = 0;
  bool scanned_ = false;
  std::vector<std::pair<std::uint16_t, std::string>> schemas_;  ///< (id, name)
  std::vector<BagConnection> connections_;
  std::vector<int> connectionOfChannel_;  ///< channel id -> index in connections_, -1 if none
  std::vector<Span> spans_;               ///< by start time
  std::int64_t beginTime_ = INT64_MAX;
  std::int64_t endTime_ = INT64_MIN;

  std::vector<bool> wanted_;  ///< by index in connections_
  std::int64_t start_ = 0, end_ = INT64_MAX;
  size_t nextSpan_ = 0;
  std::vector<std::unique_ptr<Loaded>> active_, spare_;
  std::vector<std::uint8_t> compressed_;
};

}  // namespace corimp::bag2
