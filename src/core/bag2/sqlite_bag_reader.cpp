#include "corimp/bag2/sqlite_bag_reader.h"

#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "corimp/data/error.h"

namespace corimp::bag2 {
namespace {

/// a file path as an sqlite URI path (RFC 3986: the characters a URI gives a meaning escaped)
std::string uriPath(const std::string& path) {
  std::string out;
  for (const char c : std::filesystem::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#') {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", static_cast<unsigned char>(c));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

/// \brief Finalises a statement when it goes out of scope.
struct Statement {
  sqlite3_stmt* statement;
  ~Statement() { sqlite3_finalize(statement); }
};

}  // namespace

SqliteBagReader::SqliteBagReader(const std::string& path) : path_(path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such sqlite3 bag file");
  checkHeader();
  // immutable: no lock, journal or -wal file is read or written (the fixtures are read-only, a bag is never changed)
  const std::string uri = "file:" + uriPath(path) + "?immutable=1";
  if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw Error(path_ + ": cannot open as sqlite3 (" + why + ")");
  }
  try {
    Statement topics{prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")};
    int step;
    while ((step = sqlite3_step(topics.statement)) == SQLITE_ROW) {
      BagConnection connection;
      const std::int64_t id = sqlite3_column_int64(topics.statement, 0);
      connection.id = static_cast<std::uint32_t>(id);
      const auto text = [&](int column) {
        const unsigned char* value = sqlite3_column_text(topics.statement, column);
        return value ? std::string(reinterpret_cast<const char*>(value)) : std::string();
      };
      connection.topic = text(1);
      connection.datatype = text(2);
      connection.encoding = text(3);
      connectionOfTopic_.emplace_back(id, connections_.size());
      connections_.push_back(std::move(connection));
    }
    if (step != SQLITE_DONE) fail("cannot read the topics table");
    Statement span{prepare("SELECT MIN(timestamp), MAX(timestamp) FROM messages")};
    if (sqlite3_step(span.statement) != SQLITE_ROW) fail("cannot read the messages table");
    if (sqlite3_column_type(span.statement, 0) != SQLITE_NULL) {
      beginTime_ = sqlite3_column_int64(span.statement, 0);
      endTime_ = sqlite3_column_int64(span.statement, 1);
    }
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

SqliteBagReader::~SqliteBagReader() {
  sqlite3_finalize(rows_);
  sqlite3_close(db_);
}

void SqliteBagReader::fail(const std::string& what) const {
  throw Error(path_ + ": " + what + " (" + (db_ ? sqlite3_errmsg(db_) : "no database") +
              "; a truncated or corrupted rosbag2 sqlite3 file?)");
}

void SqliteBagReader::checkHeader() const {
  // sqlite's file format (sqlite.org/fileformat.html): a 100-byte header, page size at 16 (big-endian
  // u16, 1 meaning 65536), the page count at 28, valid when the change counter at 24 equals the one at 92.
  std::ifstream file(path_, std::ios::binary);
  unsigned char header[100] = {};
  file.read(reinterpret_cast<char*>(header), sizeof header);
  if (file.gcount() != sizeof header || std::memcmp(header, "SQLite format 3", 16) != 0)
    throw Error(path_ + ": not an sqlite3 database (no 'SQLite format 3' header), expected a rosbag2 .db3 file");
  const auto be32 = [&](int at) {
    return std::uint32_t(header[at]) << 24 | std::uint32_t(header[at + 1]) << 16 | std::uint32_t(header[at + 2]) << 8 |
           header[at + 3];
  };
  const std::uint64_t page_size = header[16] == 0 && header[17] == 1 ? 65536 : (header[16] << 8 | header[17]);
  const std::uint64_t expected = page_size * be32(28);
  const std::uint64_t size = std::filesystem::file_size(path_);
  if (be32(24) == be32(92) && size < expected)
    throw Error(path_ + ": truncated (" + std::to_string(size) + " bytes, its header says " + std::to_string(expected) +
                ")");
}

sqlite3_stmt* SqliteBagReader::prepare(const std::string& sql) const {
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK)
    fail("not a rosbag2 database: '" + sql + "' fails");
  return statement;
}

std::int64_t SqliteBagReader::select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) {
  std::string ids;
  for (const BagConnection& connection : connections_)
    if (topics.count(connection.topic)) ids += (ids.empty() ? "" : ",") + std::to_string(connection.id);
  const std::string where = " FROM messages WHERE topic_id IN (" + ids + ") AND timestamp BETWEEN ?1 AND ?2";
  Statement count{prepare("SELECT COUNT(*)" + where)};
  sqlite3_bind_int64(count.statement, 1, start);
  sqlite3_bind_int64(count.statement, 2, end);
  if (sqlite3_step(count.statement) != SQLITE_ROW) fail("cannot count the messages");
  // equal timestamps in insertion order, as rosbag2's reader gives them
  rows_ = prepare("SELECT topic_id, timestamp, data" + where + " ORDER BY timestamp, id");
  sqlite3_bind_int64(rows_, 1, start);
  sqlite3_bind_int64(rows_, 2, end);
  return sqlite3_column_int64(count.statement, 0);
}

bool SqliteBagReader::next(BagMessage& message) {
  const int step = sqlite3_step(rows_);
  if (step == SQLITE_DONE) return false;
  if (step != SQLITE_ROW) fail("cannot read the messages");
  const std::int64_t topic = sqlite3_column_int64(rows_, 0);
  const auto found = std::find_if(connectionOfTopic_.begin(), connectionOfTopic_.end(),
                                  [&](const auto& entry) { return entry.first == topic; });
  message.time = sqlite3_column_int64(rows_, 1);
  message.connection = &connections_[found->second];  // the query asked for known topics only
  message.data = static_cast<const std::uint8_t*>(sqlite3_column_blob(rows_, 2));
  message.size = static_cast<std::uint32_t>(sqlite3_column_bytes(rows_, 2));
  return true;
}

}  // namespace corimp::bag2
