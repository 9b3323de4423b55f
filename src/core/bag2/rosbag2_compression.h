#pragma once
// Private to bag2/: rosbag2's own compression (`ros2 bag record --compression-mode file|message
// --compression-format zstd`), read without ROS 2. File mode: each storage file is one zstd file
// (<name>.db3.zstd, <name>.mcap.zstd), decompressed into a temporary file that lives as long as its reader.
// Message mode: each message's CDR payload is a zstd frame, decompressed as it is read.

#include <memory>
#include <string>
#include <vector>

#include "corimp/stream/message_source.h"

namespace corimp::bag2 {

/// `compressed` (a storage file rosbag2 zstd-compressed whole) decompressed into a temporary file, read through
/// `open(temporary path)`; the temporary file is removed with the returned source, which names `compressed`.
std::unique_ptr<MessageSource> openCompressedStorage(const std::string& compressed,
                                                     std::unique_ptr<MessageSource> (*open)(const std::string& path));

/// `source` whose every message payload, a zstd frame, comes out decompressed.
std::unique_ptr<MessageSource> decompressingMessages(std::unique_ptr<MessageSource> source);

}  // namespace corimp::bag2
