#include "corimp/bag2/mcap_reader.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>

#include "corimp/bag2/decompress.h"
#include "corimp/data/error.h"

namespace corimp::bag2 {
namespace {

// MCAP (foxglove/mcap, website/docs/spec/index.md): magic, then records of <opcode u8, length u64,
// content>, then magic; integers little-endian, strings and byte arrays with a length prefix.
constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
constexpr std::uint8_t kOpHeader = 0x01, kOpFooter = 0x02, kOpSchema = 0x03, kOpChannel = 0x04, kOpMessage = 0x05,
                       kOpChunk = 0x06, kOpMessageIndex = 0x07, kOpChunkIndex = 0x08, kOpDataEnd = 0x0F;
constexpr std::uint64_t kRecordHead = 9;                        ///< opcode and length
constexpr std::uint64_t kFooterSize = kRecordHead + 8 + 8 + 4;  ///< summary_start, summary_offset_start, crc
constexpr std::uint64_t kMessageHead = 2 + 4 + 8 + 8;           ///< channel, sequence, log_time, publish_time
constexpr std::uint64_t kMaxChunk = 1ull << 32;                 ///< message offsets in a chunk are 32-bit here

/// CRC-32 (ISO-HDLC, zlib's): what MCAP's crc fields hold.
std::uint32_t crc32(const std::uint8_t* data, std::uint64_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::uint64_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

/// \brief Reads the fields of one record's content; running past its end is a Error("…").
class Fields {
 public:
  Fields(const std::uint8_t* p, std::uint64_t size, const char* what) : p_(p), left_(size), what_(what) {}
  const std::uint8_t* take(std::uint64_t n) {
    if (n > left_) throw Error(std::string("a ") + what_ + " record ends inside a field");
    const std::uint8_t* at = p_;
    p_ += n;
    left_ -= n;
    return at;
  }
  template <class T>
  T number() {
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string string() {
    const std::uint32_t n = number<std::uint32_t>();
    return std::string(reinterpret_cast<const char*>(take(n)), n);
  }
  void skipBytes32() { take(number<std::uint32_t>()); }
  std::uint64_t left() const { return left_; }

 private:
  const std::uint8_t* p_;
  std::uint64_t left_;
  const char* what_;
};

std::uint64_t u64(const std::uint8_t* p) {
  std::uint64_t value;
  std::memcpy(&value, p, 8);
  return value;
}

/// a log time as the converter's signed ns (times beyond 2262 are corrupt, not late)
std::int64_t logTime(std::uint64_t t) {
  return t > static_cast<std::uint64_t>(INT64_MAX) ? INT64_MAX : std::int64_t(t);
}

}  // namespace

McapReader::McapReader(const std::string& path) : path_(path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such MCAP file");
  fileSize_ = std::filesystem::file_size(path);
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw Error(path + ": cannot open MCAP file");
  try {
    std::vector<std::uint8_t> bytes;
    if (fileSize_ < 2 * sizeof kMagic)
      throw Error(path_ + ": not an MCAP file (" + std::to_string(fileSize_) + " bytes)");
    readAt(0, sizeof kMagic + kRecordHead, bytes);
    if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
      throw Error(path_ + ": not an MCAP file (no MCAP magic at the start)");
    if (bytes[sizeof kMagic] != kOpHeader) fail("no Header record after the magic");
    readAt(fileSize_ - sizeof kMagic, sizeof kMagic, bytes);
    if (fileSize_ < 2 * sizeof kMagic + kFooterSize || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
      fail("no MCAP magic at the end: the file is truncated (a recording that was not closed?)");
    const std::uint64_t footer_at = fileSize_ - sizeof kMagic - kFooterSize;
    readAt(footer_at, kFooterSize, bytes);
    if (bytes[0] != kOpFooter || u64(&bytes[1]) != kFooterSize - kRecordHead) fail("no Footer record before the end");
    const std::uint64_t summary_start = u64(&bytes[kRecordHead]);
    if (summary_start != 0) readSummary(summary_start, footer_at);
    if (spans_.empty()) scan();
    std::stable_sort(spans_.begin(), spans_.end(), [](const Span& a, const Span& b) { return a.start < b.start; });
    for (const Span& span : spans_) {
      bool holds = !span.counted;
      for (const auto& [channel, count] : span.counts) holds = holds || count > 0;
      if (!holds) continue;
      beginTime_ = std::min(beginTime_, span.start);
      endTime_ = std::max(endTime_, span.end);
    }
  } catch (...) {
    std::fclose(file_);
    throw;
  }
}

McapReader::~McapReader() {
  if (file_) std::fclose(file_);
}

void McapReader::fail(const std::string& what) const {
  throw Error(path_ + ": " + what + " (a truncated or corrupted MCAP file)");
}

void McapReader::readAt(std::uint64_t offset, std::uint64_t size, std::vector<std::uint8_t>& out) const {
  // A size is checked against the file before it sizes a buffer: a corrupted one must not allocate 4 GiB.
  if (offset > fileSize_ || size > fileSize_ - offset)
    fail("a record at byte " + std::to_string(offset) + " runs past the end of the file (" + std::to_string(fileSize_) +
         " bytes)");
  out.resize(size);
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(out.data(), 1, size, file_) != size)
    fail("cannot read " + std::to_string(size) + " bytes at byte " + std::to_string(offset));
}

void McapReader::addSchema(const std::uint8_t* content, std::uint64_t length) {
  Fields f(content, length, "Schema");
  const std::uint16_t id = f.number<std::uint16_t>();
  std::string name = f.string();
  for (const auto& [known, known_name] : schemas_)
    if (known == id) return;
  schemas_.emplace_back(id, std::move(name));
}

void McapReader::addChannel(const std::uint8_t* content, std::uint64_t length) {
  Fields f(content, length, "Channel");
  const std::uint16_t id = f.number<std::uint16_t>();
  const std::uint16_t schema = f.number<std::uint16_t>();
  BagConnection connection;
  connection.id = id;
  connection.topic = f.string();
  connection.encoding = f.string();
  f.skipBytes32();                                                                // metadata
  if (id < connectionOfChannel_.size() && connectionOfChannel_[id] >= 0) return;  // summary and data both hold it
  for (const auto& [known, name] : schemas_)
    if (known == schema && schema != 0) connection.datatype = name;
  if (schema != 0 && connection.datatype.empty())
    fail("channel " + std::to_string(id) + " ('" + connection.topic + "') names schema " + std::to_string(schema) +
         ", which no Schema record before it defines");
  if (connectionOfChannel_.size() <= id) connectionOfChannel_.resize(id + 1, -1);
  connectionOfChannel_[id] = static_cast<int>(connections_.size());
  connections_.push_back(std::move(connection));
}

void McapReader::readSummary(std::uint64_t summary_start, std::uint64_t footer_at) {
  if (summary_start < sizeof kMagic || summary_start > footer_at)
    fail("the footer's summary_start " + std::to_string(summary_start) + " is outside the file");
  std::vector<std::uint8_t> summary;
  readAt(summary_start, footer_at + kRecordHead + 16 - summary_start, summary);  // through summary_offset_start
  std::vector<std::uint8_t> footer;
  readAt(footer_at + kRecordHead + 16, 4, footer);
  std::uint32_t crc;
  std::memcpy(&crc, footer.data(), 4);
  if (crc != 0 && crc32(summary.data(), summary.size()) != crc) fail("the summary section fails its CRC");
  const std::uint64_t size = footer_at - summary_start;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
  try {
    for (std::uint64_t at = 0; at < size;) {
      if (size - at < kRecordHead) fail("the summary section ends inside a record");
      const std::uint8_t op = summary[at];
      const std::uint64_t length = u64(&summary[at + 1]);
      if (length > size - at - kRecordHead) fail("the summary section ends inside a record");
      const std::uint8_t* content = &summary[at + kRecordHead];
      if (op == kOpSchema) addSchema(content, length);
      if (op == kOpChannel) addChannel(content, length);
      if (op == kOpChunkIndex) {
        Fields f(content, length, "Chunk Index");
        Span span;
        span.start = logTime(f.number<std::uint64_t>());
        span.end = logTime(f.number<std::uint64_t>());
        span.offset = f.number<std::uint64_t>();
        f.number<std::uint64_t>();  // chunk_length
        // message_index_offsets: (channel u16, offset u64) pairs
        const std::uint32_t bytes = f.number<std::uint32_t>();
        Fields map(f.take(bytes), bytes, "Chunk Index");
        index_offsets.clear();
        while (map.left() >= 10) {
          const std::uint16_t channel = map.number<std::uint16_t>();
          index_offsets.emplace_back(channel, map.number<std::uint64_t>());
        }
        spans_.push_back(std::move(span));
        countFromMessageIndex(spans_.back(), index_offsets);
      }
      at += kRecordHead + length;
    }
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(path_, 0) == 0) throw;
    fail(what + " in the summary section");
  }
}

void McapReader::countFromMessageIndex(Span& span,
                                       const std::vector<std::pair<std::uint16_t, std::uint64_t>>& offsets) {
  if (offsets.empty()) return;  // no message indexing: the chunk may hold any channel
  std::vector<std::uint8_t> head;
  for (const auto& [channel, offset] : offsets) {
    readAt(offset, kRecordHead + 2 + 4, head);
    std::uint32_t bytes;
    std::memcpy(&bytes, &head[kRecordHead + 2], 4);
    if (head[0] != kOpMessageIndex || u64(&head[1]) < 6 || bytes > u64(&head[1]) - 6)
      fail("no Message Index record at byte " + std::to_string(offset) + ", where the Chunk Index points");
    span.counts.emplace_back(channel, bytes / 16);  // (log_time, offset) pairs
  }
  span.counted = true;
}

void McapReader::scan() {
  scanned_ = true;
  std::vector<std::uint8_t> head;
  Loaded scratch;
  Span run;
  run.chunk = false;
  const auto close_run = [&] {
    if (run.length == 0) return;
    load(run, scratch, /*learn=*/true);
    spans_.push_back(run);
    run = Span();
    run.chunk = false;
  };
  for (std::uint64_t at = sizeof kMagic; at < fileSize_ - sizeof kMagic;) {
    readAt(at, kRecordHead, head);
    const std::uint8_t op = head[0];
    const std::uint64_t length = u64(&head[1]);
    if (length > fileSize_ - at - kRecordHead)
      fail("a record at byte " + std::to_string(at) + " runs past the end of the file");
    if (op == kOpDataEnd || op == kOpFooter) break;
    if (op == kOpSchema || op == kOpChannel) {
      std::vector<std::uint8_t> content;
      readAt(at + kRecordHead, length, content);
      try {
        op == kOpSchema ? addSchema(content.data(), length) : addChannel(content.data(), length);
      } catch (const Error& e) {
        if (std::string(e.what()).rfind(path_, 0) == 0) throw;
        fail(std::string(e.what()) + " at byte " + std::to_string(at));
      }
    } else if (op == kOpMessage) {
      if (run.length == 0) run.offset = at;
      run.length = at + kRecordHead + length - run.offset;
    } else if (op == kOpChunk) {
      close_run();
      Span chunk;
      chunk.offset = at;
      load(chunk, scratch, /*learn=*/true);
      spans_.push_back(std::move(chunk));
    }
    at += kRecordHead + length;
  }
  close_run();
}

void McapReader::load(Span& span, Loaded& into, bool learn) {
  into.offset = span.offset;
  into.entries.clear();
  into.next = 0;
  const std::string where = (span.chunk ? "the chunk at byte " : "the messages at byte ") + std::to_string(span.offset);
  if (!span.chunk) {
    readAt(span.offset, span.length, into.data);
  } else {
    std::vector<std::uint8_t>& head = compressed_;
    readAt(span.offset, kRecordHead + 8 + 8 + 8 + 4 + 4, head);
    const std::uint64_t length = u64(&head[1]);
    if (head[0] != kOpChunk) fail("no Chunk record at byte " + std::to_string(span.offset));
    std::uint32_t crc, compression_length;
    std::memcpy(&crc, &head[kRecordHead + 24], 4);
    std::memcpy(&compression_length, &head[kRecordHead + 28], 4);
    const std::int64_t start = logTime(u64(&head[kRecordHead])), end = logTime(u64(&head[kRecordHead + 8]));
    const std::uint64_t uncompressed = u64(&head[kRecordHead + 16]);
    const std::uint64_t fixed = 8 + 8 + 8 + 4 + 4;
    if (compression_length > 64 || length < fixed + compression_length + 8) fail(where + " has a malformed header");
    std::vector<std::uint8_t> tail;
    readAt(span.offset + kRecordHead + fixed, compression_length + 8, tail);
    const std::string compression(reinterpret_cast<const char*>(tail.data()), compression_length);
    const std::uint64_t stored = u64(&tail[compression_length]);
    if (stored > length - fixed - compression_length - 8) fail(where + " is longer than its record");
    if (uncompressed >= kMaxChunk) fail(where + " claims " + std::to_string(uncompressed) + " bytes");
    if (learn) {
      span.start = start;
      span.end = end;
    }
    const std::uint64_t records_at = span.offset + kRecordHead + fixed + compression_length + 8;
    if (compression.empty()) {
      if (stored != uncompressed) fail(where + " is uncompressed but its sizes differ");
      readAt(records_at, stored, into.data);
    } else {
      readAt(records_at, stored, compressed_);
      try {
        decompress(compression, compressed_.data(), stored, uncompressed, into.data);
      } catch (const Error& e) {
        fail(where + ": " + e.what());
      }
    }
    if (crc != 0 && crc32(into.data.data(), into.data.size()) != crc) fail(where + " fails its CRC");
  }
  if (into.data.size() >= kMaxChunk) fail(where + " is larger than 4 GiB");
  parseRecords(span, into, learn);
  // equal times in write order, as rosbag2's own reader gives them
  std::stable_sort(into.entries.begin(), into.entries.end(),
                   [](const Entry& a, const Entry& b) { return a.time < b.time; });
}

void McapReader::parseRecords(Span& span, Loaded& into, bool learn) {
  const std::vector<std::uint8_t>& data = into.data;
  const std::uint64_t size = data.size();
  const std::string where = (span.chunk ? "the chunk at byte " : "the messages at byte ") + std::to_string(span.offset);
  std::vector<std::uint64_t> counts;  // by channel id, when learning
  bool first = true;
  for (std::uint64_t at = 0; at < size;) {
    if (size - at < kRecordHead) fail(where + " ends inside a record");
    const std::uint8_t op = data[at];
    const std::uint64_t length = u64(&data[at + 1]);
    if (length > size - at - kRecordHead) fail(where + " ends inside a record");
    const std::uint8_t* content = &data[at + kRecordHead];
    if (learn && (op == kOpSchema || op == kOpChannel)) {
      try {
        op == kOpSchema ? addSchema(content, length) : addChannel(content, length);
      } catch (const Error& e) {
        if (std::string(e.what()).rfind(path_, 0) == 0) throw;
        fail(where + ": " + e.what());
      }
    }
    if (op == kOpMessage) {
      if (length < kMessageHead) fail(where + " holds a Message record shorter than its header");
      std::uint16_t channel;
      std::memcpy(&channel, content, 2);
      const std::int64_t time = logTime(u64(content + 6));
      const int connection = channel < connectionOfChannel_.size() ? connectionOfChannel_[channel] : -1;
      if (connection < 0)
        fail(where + " holds a message on channel " + std::to_string(channel) + ", which no Channel record defines");
      if (learn) {
        if (counts.size() <= channel) counts.resize(channel + 1, 0);
        ++counts[channel];
        if (!span.chunk) {  // a run's times come from its messages
          span.start = first ? time : std::min(span.start, time);
          span.end = first ? time : std::max(span.end, time);
          first = false;
        }
      } else if (wanted_[connection] && time >= start_ && time <= end_) {
        into.entries.push_back({time, static_cast<std::uint32_t>(connection),
                                static_cast<std::uint32_t>(at + kRecordHead + kMessageHead),
                                static_cast<std::uint32_t>(length - kMessageHead)});
      }
    }
    at += kRecordHead + length;
  }
  if (learn) {
    span.counts.clear();
    for (size_t channel = 0; channel < counts.size(); ++channel)
      if (counts[channel] > 0) span.counts.emplace_back(static_cast<std::uint16_t>(channel), counts[channel]);
    span.counted = true;
  }
}

std::int64_t McapReader::select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) {
  start_ = start;
  end_ = end;
  wanted_.assign(connections_.size(), false);
  for (size_t c = 0; c < connections_.size(); ++c) wanted_[c] = topics.count(connections_[c].topic) > 0;
  std::int64_t total = 0;
  for (Span& span : spans_) {
    if (span.end < start_ || span.start > end_) continue;
    if (!span.counted) ++total;  // unknown: at least it may hold one
    for (const auto& [channel, count] : span.counts) {
      const int connection = channel < connectionOfChannel_.size() ? connectionOfChannel_[channel] : -1;
      if (connection >= 0 && wanted_[connection]) total += static_cast<std::int64_t>(count);
    }
  }
  return total;
}

bool McapReader::next(BagMessage& message) {
  const auto earliest = [&]() -> Loaded* {
    Loaded* best = nullptr;
    for (const auto& loaded : active_) {
      const Entry& head = loaded->entries[loaded->next];
      if (best == nullptr || head.time < best->entries[best->next].time ||
          (head.time == best->entries[best->next].time && loaded->offset < best->offset))
        best = loaded.get();
    }
    return best;
  };
  // Every span that may hold a message before the earliest loaded one is loaded first: overlapping
  // chunks are merged, chunks in time order are read one at a time.
  for (; nextSpan_ < spans_.size(); ++nextSpan_) {
    Span& span = spans_[nextSpan_];
    const Loaded* best = earliest();
    if (best != nullptr && best->entries[best->next].time < span.start) break;
    if (span.end < start_ || span.start > end_) continue;
    const bool holds_wanted = !span.counted || std::any_of(span.counts.begin(), span.counts.end(), [&](const auto& c) {
      return c.first < connectionOfChannel_.size() && connectionOfChannel_[c.first] >= 0 &&
             wanted_[connectionOfChannel_[c.first]];
    });
    if (!holds_wanted) continue;
    std::unique_ptr<Loaded> loaded;
    if (spare_.empty()) {
      loaded = std::make_unique<Loaded>();
    } else {
      loaded = std::move(spare_.back());
      spare_.pop_back();
    }
    load(span, *loaded, /*learn=*/false);
    (loaded->entries.empty() ? spare_ : active_).push_back(std::move(loaded));
  }
  Loaded* best = earliest();
  if (best == nullptr) return false;
  const Entry& entry = best->entries[best->next++];
  message.time = entry.time;
  message.connection = &connections_[entry.connection];
  message.data = best->data.data() + entry.offset;
  message.size = entry.size;
  if (best->next == best->entries.size()) {
    // kept until the next call: `message.data` points into it
    for (auto& loaded : active_)
      if (loaded.get() == best) {
        spare_.push_back(std::move(loaded));
        break;
      }
    active_.erase(std::remove(active_.begin(), active_.end(), nullptr), active_.end());
  }
  return true;
}

}  // namespace corimp::bag2
