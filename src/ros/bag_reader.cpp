#include "corimp/ros/bag_reader.h"

#include <roslz4/lz4s.h>
#include <rosbag/bag.h>
#include <rosbag/query.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>

#include "corimp/data/error.h"

namespace corimp {
namespace {

// Bag format 2.0 (wiki.ros.org/Bags/Format/2.0): records of <header length, header fields
// "name=value", data length, data>; the op field says what a record is.
constexpr std::uint8_t kOpMessageData = 0x02;
constexpr std::uint8_t kOpBagHeader = 0x03;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;
constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::uint32_t kMaxConnectionId = 1u << 20;  ///< far above any real bag's count of topics

using Fields = std::map<std::string, std::string>;

std::uint32_t u32(const std::uint8_t* p) {
  std::uint32_t value;
  std::memcpy(&value, p, 4);
  return value;
}

std::uint64_t u64(const std::uint8_t* p) {
  std::uint64_t value;
  std::memcpy(&value, p, 8);
  return value;
}

/// a bag time field (uint32 seconds, uint32 nanoseconds) in ns
std::int64_t timeField(const std::uint8_t* p) { return std::int64_t(u32(p)) * 1'000'000'000 + u32(p + 4); }

/// Parses header fields; returns false if they run past `size`.
bool parseFields(const std::uint8_t* p, std::uint32_t size, Fields& fields) {
  fields.clear();
  for (std::uint32_t at = 0; at < size;) {
    if (size - at < 4) return false;
    const std::uint32_t length = u32(p + at);
    at += 4;
    if (length > size - at) return false;
    const char* field = reinterpret_cast<const char*>(p + at);
    const char* equals = static_cast<const char*>(std::memchr(field, '=', length));
    if (equals == nullptr) return false;
    fields[std::string(field, equals)] = std::string(equals + 1, field + length);
    at += length;
  }
  return true;
}

/// \brief The bytes of one rosbag::View message: MessageInstance::write's stream (only advance() is used).
struct ViewBytes {
  std::vector<std::uint8_t>& buffer;
  std::uint32_t size = 0;
  std::uint8_t* advance(std::uint32_t n) {
    if (buffer.size() < n) buffer.resize(n);
    size = n;
    return buffer.data();
  }
};

}  // namespace

struct BagReader::ViewCursor {
  rosbag::View::iterator it;
};

BagReader::BagReader(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no such bag file");
  if (std::filesystem::is_directory(path)) throw Error(path + ": is a directory, expected a bag file");
  fileSize_ = std::filesystem::file_size(path);
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw Error(path + ": cannot open bag file");
  try {
    readIndex();
  } catch (...) {
    std::fclose(file_);
    throw;
  }
}

BagReader::~BagReader() {
  cursor_.reset();
  view_.reset();
  if (file_) std::fclose(file_);
}

void BagReader::fail(const std::string& what) const {
  throw Error(path_ + ": " + what + "; if the bag is truncated or was not closed, run 'rosbag reindex " + path_ + "'");
}

void BagReader::readIndex() {
  char magic[sizeof kMagic - 1];
  if (std::fread(magic, 1, sizeof magic, file_) != sizeof magic || std::memcmp(magic, "#ROSBAG V", 9) != 0)
    throw Error(path_ + ": not a ROS bag (no '#ROSBAG' line at the start)");
  const auto read_record = [&](Fields& fields, std::vector<std::uint8_t>& data, const char* what) {
    std::uint8_t length[4];
    std::vector<std::uint8_t> header;
    // A length is checked against the file before it sizes a buffer: a corrupted one must not allocate 4 GiB.
    if (std::fread(length, 1, 4, file_) != 4 || u32(length) > fileSize_) fail(std::string("cannot read the ") + what);
    header.resize(u32(length));
    if (std::fread(header.data(), 1, header.size(), file_) != header.size() ||
        !parseFields(header.data(), static_cast<std::uint32_t>(header.size()), fields) ||
        std::fread(length, 1, 4, file_) != 4 || u32(length) > fileSize_)
      fail(std::string("cannot read the ") + what);
    data.resize(u32(length));
    if (std::fread(data.data(), 1, data.size(), file_) != data.size()) fail(std::string("cannot read the ") + what);
  };
  const auto op_of = [](const Fields& fields) {
    const auto op = fields.find("op");
    return op != fields.end() && op->second.size() == 1 ? static_cast<std::uint8_t>(op->second[0]) : 0;
  };
  const auto field = [&](const Fields& fields, const char* name, size_t size, const char* what) {
    const auto found = fields.find(name);
    if (found == fields.end() || found->second.size() != size)
      fail(std::string(what) + " has no valid '" + name + "' field");
    return reinterpret_cast<const std::uint8_t*>(found->second.data());
  };

  if (std::memcmp(magic, kMagic, sizeof magic) != 0) {
    viewReason_ = "bag format " + std::string(magic + 9, 3) + " (streamed only for 2.0)";
  } else {
    Fields fields;
    std::vector<std::uint8_t> data;
    read_record(fields, data, "bag header");
    if (op_of(fields) != kOpBagHeader) fail("the bag header record is missing");
    const std::uint64_t index_pos = u64(field(fields, "index_pos", 8, "the bag header"));
    const std::uint32_t connection_count = u32(field(fields, "conn_count", 4, "the bag header"));
    const std::uint32_t chunk_count = u32(field(fields, "chunk_count", 4, "the bag header"));
    if (index_pos == 0)
      throw Error(path_ + ": bag is not indexed (a recording that was not closed?); run 'rosbag reindex " + path_ +
                  "' first");
    if (index_pos >= fileSize_) fail("the index is past the end of the file (" + std::to_string(fileSize_) + " bytes)");
    if (fields.count("encryptor") && !fields.at("encryptor").empty()) viewReason_ = "encrypted bag";
    if (std::fseek(file_, static_cast<long>(index_pos), SEEK_SET) != 0) fail("cannot seek to the index");
    for (std::uint32_t i = 0; i < connection_count; ++i) {
      read_record(fields, data, "connection records");
      if (op_of(fields) != kOpConnection) fail("the index holds no connection record where one is expected");
      BagConnection connection;
      connection.id = u32(field(fields, "conn", 4, "a connection record"));
      // ids index a table: rosbag numbers connections from 0, so a huge one is a corrupted record
      if (connection.id >= kMaxConnectionId) fail("a connection record has id " + std::to_string(connection.id));
      connection.topic = fields["topic"];
      Fields header;
      if (!parseFields(data.data(), static_cast<std::uint32_t>(data.size()), header))
        fail("a connection header is malformed");
      connection.datatype = header["type"];
      connection.md5sum = header["md5sum"];
      if (connectionIndex_.size() <= connection.id) connectionIndex_.resize(connection.id + 1, -1);
      connectionIndex_[connection.id] = static_cast<int>(connections_.size());
      connections_.push_back(std::move(connection));
    }
    for (std::uint32_t i = 0; i < chunk_count; ++i) {
      read_record(fields, data, "chunk info records");
      if (op_of(fields) != kOpChunkInfo) fail("the index holds no chunk info record where one is expected");
      Chunk chunk;
      chunk.position = u64(field(fields, "chunk_pos", 8, "a chunk info record"));
      chunk.start_time = timeField(field(fields, "start_time", 8, "a chunk info record"));
      chunk.end_time = timeField(field(fields, "end_time", 8, "a chunk info record"));
      for (size_t at = 0; at + 8 <= data.size(); at += 8) chunk.counts.emplace_back(u32(&data[at]), u32(&data[at + 4]));
      chunks_.push_back(std::move(chunk));
    }
    std::sort(chunks_.begin(), chunks_.end(), [](const Chunk& a, const Chunk& b) { return a.position < b.position; });
    for (const Chunk& chunk : chunks_) {
      beginTime_ = std::min(beginTime_, chunk.start_time);
      endTime_ = std::max(endTime_, chunk.end_time);
    }
    // Chunks in file order must also be in time order for a chunk-by-chunk read to be time-ordered.
    for (size_t i = 1; i < chunks_.size(); ++i)
      if (chunks_[i].start_time < chunks_[i - 1].end_time)
        viewReason_ = "chunks overlap in time (written out of order)";
    // A bag is compressed one way throughout (rosbag record --bz2 / --lz4): the first chunk tells.
    if (!chunks_.empty()) {
      if (std::fseek(file_, static_cast<long>(chunks_.front().position), SEEK_SET) != 0) fail("cannot seek to a chunk");
      read_record(fields, data, "first chunk");
      if (fields["compression"] == "bz2") viewReason_ = "bz2-compressed";
    }
  }
  if (viewReason_.empty()) return;

  // rosbag::View orders any bag through its per-message index.
  bag_ = std::make_unique<rosbag::Bag>();
  try {
    bag_->open(path_, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw Error(path_ + ": bag is not indexed (a recording that was not closed?); run 'rosbag reindex " + path_ +
                "' first");
  } catch (const rosbag::BagException& e) {
    fail("cannot read bag (" + std::string(e.what()) + ")");
  }
  connections_.clear();
  connectionIndex_.clear();
  rosbag::View all(*bag_);
  for (const rosbag::ConnectionInfo* info : all.getConnections())
    connections_.push_back({info->id, info->topic, info->datatype, info->md5sum});
  if (all.size() > 0) {
    beginTime_ = static_cast<std::int64_t>(all.getBeginTime().toNSec());
    endTime_ = static_cast<std::int64_t>(all.getEndTime().toNSec());
  }
}

std::int64_t BagReader::select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) {
  start_ = start;
  end_ = end;
  if (bag_) {
    const ros::Time from = ros::Time().fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(start, 1)));
    const ros::Time to = end == INT64_MAX ? ros::TIME_MAX : ros::Time().fromNSec(static_cast<std::uint64_t>(end));
    view_ = std::make_unique<rosbag::View>(
        *bag_, rosbag::TopicQuery(std::vector<std::string>(topics.begin(), topics.end())), from, to);
    cursor_ = std::make_unique<ViewCursor>(ViewCursor{view_->begin()});
    return view_->size();
  }
  wanted_.assign(connectionIndex_.size(), false);
  for (const BagConnection& connection : connections_) wanted_[connection.id] = topics.count(connection.topic) > 0;
  std::int64_t total = 0;
  for (const Chunk& chunk : chunks_) {
    if (chunk.end_time < start_ || chunk.start_time > end_) continue;
    for (const auto& [connection, count] : chunk.counts)
      if (connection < wanted_.size() && wanted_[connection]) total += count;
  }
  return total;
}

bool BagReader::next(BagMessage& message) {
  if (bag_) return nextFromView(message);
  while (nextEntry_ == entries_.size())
    if (!loadNextChunk()) return false;
  const Entry& entry = entries_[nextEntry_++];
  message.time = entry.time;
  message.connection = &connections_[connectionIndex_[entry.connection]];
  message.data = chunkData_.data() + entry.offset;
  message.size = entry.size;
  return true;
}

bool BagReader::nextFromView(BagMessage& message) {
  try {
    if (cursor_->it == view_->end()) return false;
    const rosbag::MessageInstance& instance = *cursor_->it;
    ViewBytes bytes{viewData_};
    instance.write(bytes);
    message.time = static_cast<std::int64_t>(instance.getTime().toNSec());
    const auto connection = std::find_if(connections_.begin(), connections_.end(),
                                         [&](const BagConnection& c) { return c.topic == instance.getTopic(); });
    message.connection = &*connection;
    message.data = viewData_.data();
    message.size = bytes.size;
    ++cursor_->it;
    return true;
  } catch (const ros::Exception& e) {
    fail("reading failed (" + std::string(e.what()) + ")");
  }
}

bool BagReader::loadNextChunk() {
  entries_.clear();
  nextEntry_ = 0;
  for (; nextChunk_ < chunks_.size(); ++nextChunk_) {
    const Chunk& chunk = chunks_[nextChunk_];
    if (chunk.end_time < start_ || chunk.start_time > end_) continue;
    const bool has_wanted = std::any_of(chunk.counts.begin(), chunk.counts.end(), [&](const auto& count) {
      return count.first < wanted_.size() && wanted_[count.first];
    });
    if (has_wanted) break;
  }
  if (nextChunk_ == chunks_.size()) return false;
  const Chunk& chunk = chunks_[nextChunk_++];

  // the chunk record: header (op, compression, size), then the (compressed) records
  const std::string where = "chunk at byte " + std::to_string(chunk.position);
  std::uint8_t length[4];
  std::vector<std::uint8_t> header;
  Fields fields;
  if (std::fseek(file_, static_cast<long>(chunk.position), SEEK_SET) != 0 || std::fread(length, 1, 4, file_) != 4 ||
      u32(length) > fileSize_)
    fail("cannot read the " + where);
  header.resize(u32(length));
  if (std::fread(header.data(), 1, header.size(), file_) != header.size() ||
      !parseFields(header.data(), static_cast<std::uint32_t>(header.size()), fields) ||
      fields["op"] != std::string(1, static_cast<char>(kOpChunk)) || fields["size"].size() != 4 ||
      std::fread(length, 1, 4, file_) != 4)
    fail("cannot read the " + where);
  const std::uint32_t stored = u32(length);
  std::uint32_t size = u32(reinterpret_cast<const std::uint8_t*>(fields["size"].data()));
  // lz4 expands at most 255-fold: a larger claimed size is a corrupted header, not a buffer to allocate
  if (stored > fileSize_ || size > 255ull * stored + 65536) fail("the " + where + " has an impossible size");
  const std::string compression = fields["compression"];
  if (compression == "none") {
    chunkData_.resize(stored);
    if (std::fread(chunkData_.data(), 1, stored, file_) != stored) fail("cannot read the " + where);
    size = stored;
  } else if (compression == "lz4") {
    compressed_.resize(stored);
    chunkData_.resize(size);
    if (std::fread(compressed_.data(), 1, stored, file_) != stored) fail("cannot read the " + where);
    unsigned int decompressed = size;
    if (roslz4_buffToBuffDecompress(reinterpret_cast<char*>(compressed_.data()), stored,
                                    reinterpret_cast<char*>(chunkData_.data()), &decompressed) != 0 ||
        decompressed != size)
      fail("cannot decompress the lz4 " + where);
  } else {
    throw Error(path_ + ": the " + where + " is '" + compression +
                "'-compressed unlike the first chunk; run "
                "'rosbag compress --lz4 " +
                path_ + "' to make the compression uniform");
  }

  // the records inside: message data (op 2, conn, time) and connection records, in write order
  for (std::uint32_t at = 0; at < size;) {
    if (size - at < 4) fail("the " + where + " ends inside a record");
    const std::uint32_t header_length = u32(&chunkData_[at]);
    if (header_length > size - at - 4) fail("the " + where + " ends inside a record");
    const std::uint8_t* fields_start = &chunkData_[at + 4];
    std::uint8_t op = 0;
    std::uint32_t connection = 0;
    std::int64_t time = 0;
    for (std::uint32_t f = 0; f + 4 <= header_length;) {  // no allocation: the hot loop of the reader
      const std::uint32_t field_length = u32(fields_start + f);
      const char* name = reinterpret_cast<const char*>(fields_start + f + 4);
      if (field_length > header_length - f - 4) fail("the " + where + " holds a malformed record header");
      if (field_length == 4 && std::memcmp(name, "op=", 3) == 0) op = static_cast<std::uint8_t>(name[3]);
      if (field_length == 9 && std::memcmp(name, "conn=", 5) == 0) connection = u32(fields_start + f + 9);
      if (field_length == 13 && std::memcmp(name, "time=", 5) == 0) time = timeField(fields_start + f + 9);
      f += 4 + field_length;
    }
    const std::uint32_t data_at = at + 4 + header_length;
    if (size - data_at < 4) fail("the " + where + " ends inside a record");
    const std::uint32_t data_length = u32(&chunkData_[data_at]);
    if (data_length > size - data_at - 4) fail("the " + where + " ends inside a record");
    if (op == kOpMessageData && connection < wanted_.size() && wanted_[connection] && time >= start_ && time <= end_)
      entries_.push_back({time, connection, data_at + 4, data_length});
    at = data_at + 4 + data_length;
  }
  // rosbag::View's order: by time, equal times in write order
  std::stable_sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.time < b.time; });
  return true;
}

}  // namespace corimp
