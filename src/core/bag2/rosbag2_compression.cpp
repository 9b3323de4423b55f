#include "rosbag2_compression.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>

#include "corimp/bag2/decompress.h"
#include "corimp/data/error.h"

namespace corimp::bag2 {
namespace {

namespace fs = std::filesystem;

/// A source that forwards to `inner_`, for the two wrappers below to change one thing each.
class ForwardingSource : public MessageSource {
 public:
  explicit ForwardingSource(std::unique_ptr<MessageSource> inner) : inner_(std::move(inner)) {}
  const std::string& path() const override { return inner_->path(); }
  const std::vector<BagConnection>& connections() const override { return inner_->connections(); }
  std::int64_t beginTime() const override { return inner_->beginTime(); }
  std::int64_t endTime() const override { return inner_->endTime(); }
  std::int64_t select(const std::set<std::string>& topics, std::int64_t start, std::int64_t end) override {
    return inner_->select(topics, start, end);
  }
  bool next(BagMessage& message) override { return inner_->next(message); }
  std::string viewReason() const override { return inner_->viewReason(); }

 protected:
  std::unique_ptr<MessageSource> inner_;
};

/// The reader of a decompressed copy; the copy goes with it, and messages name the compressed file.
class CompressedStorage : public ForwardingSource {
 public:
  CompressedStorage(std::string compressed, std::string copy, std::unique_ptr<MessageSource> inner)
      : ForwardingSource(std::move(inner)), compressed_(std::move(compressed)), copy_(std::move(copy)) {}
  ~CompressedStorage() override {
    inner_.reset();  // closes the copy before it goes
    std::error_code ignored;
    fs::remove(copy_, ignored);
  }
  const std::string& path() const override { return compressed_; }

 private:
  std::string compressed_, copy_;
};

class DecompressingMessages : public ForwardingSource {
 public:
  using ForwardingSource::ForwardingSource;
  bool next(BagMessage& message) override {
    if (!inner_->next(message)) return false;
    try {
      decompress("zstd", message.data, message.size, zstdContentSize(message.data, message.size), buffer_);
    } catch (const Error& e) {
      throw Error(path() + ": the message of topic '" + message.connection->topic + "' at " +
                  std::to_string(message.time) + " ns is not a zstd frame of a rosbag2 message-compressed bag (" +
                  e.what() + ")");
    }
    if (buffer_.size() > 0xffffffffu) throw Error(path() + ": a message of over 4 GiB");
    message.data = buffer_.data();
    message.size = static_cast<std::uint32_t>(buffer_.size());
    return true;
  }

 private:
  std::vector<std::uint8_t> buffer_;  ///< the last message, decompressed (valid until the next next())
};

}  // namespace

std::unique_ptr<MessageSource> openCompressedStorage(const std::string& compressed,
                                                     std::unique_ptr<MessageSource> (*open)(const std::string& path)) {
  static std::atomic<int> counter{0};
  const fs::path name = fs::path(compressed).stem();  // x_0.db3 of x_0.db3.zstd: the reader knows it by extension
  const std::string copy = (fs::temp_directory_path() / ("corimp-" + std::to_string(getpid()) + "-" +
                                                         std::to_string(counter++) + "-" + name.string()))
                               .string();
  try {
    decompressZstdFile(compressed, copy);
    try {
      return std::make_unique<CompressedStorage>(compressed, copy, open(copy));
    } catch (const Error& e) {
      throw Error(compressed + ", decompressed: " + e.what());
    }
  } catch (...) {
    std::error_code ignored;
    fs::remove(copy, ignored);
    throw;
  }
}

std::unique_ptr<MessageSource> decompressingMessages(std::unique_ptr<MessageSource> source) {
  return std::make_unique<DecompressingMessages>(std::move(source));
}

}  // namespace corimp::bag2
