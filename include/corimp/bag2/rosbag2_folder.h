#pragma once
// A rosbag2 bag as `ros2 bag record` leaves it: a folder with metadata.yaml naming its storage files
// (relative_file_paths: one, or several for a split bag), each an MCAP (.mcap) or sqlite3 (.db3) file.
// A storage file may also be given alone.

#include <memory>
#include <string>
#include <vector>

#include "corimp/stream/message_source.h"

namespace corimp::bag2 {

/// true if `path` is a rosbag2 folder or storage file (a directory, .mcap or .db3), not a ROS 1 bag
bool isRosbag2(const std::string& path);

/// One reader per storage file of the bag, in metadata.yaml's order; throws Error naming the file or key.
std::vector<std::unique_ptr<MessageSource>> openRosbag2(const std::string& path);

}  // namespace corimp::bag2
