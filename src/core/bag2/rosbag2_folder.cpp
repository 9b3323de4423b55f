#include "corimp/bag2/rosbag2_folder.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "corimp/bag2/mcap_reader.h"
#include "corimp/bag2/sqlite_bag_reader.h"
#include "corimp/data/error.h"
#include "rosbag2_compression.h"

namespace corimp::bag2 {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<MessageSource> openStorageFile(const std::string& path) {
  const std::string extension = fs::path(path).extension().string();
  if (extension == ".mcap") return std::make_unique<McapReader>(path);
  if (extension == ".db3") return std::make_unique<SqliteBagReader>(path);
  // rosbag2's compression_mode file: the storage file zstd-compressed whole
  if (extension == ".zstd") return openCompressedStorage(path, openStorageFile);
  throw Error(path + ": a rosbag2 storage file must be .mcap or .db3 (or either zstd-compressed, .zstd)");
}

}  // namespace

bool isRosbag2(const std::string& path) {
  const std::string extension = fs::path(path).extension().string();
  const std::string inner = fs::path(path).stem().extension().string();  // .db3 of x.db3.zstd
  return fs::is_directory(path) || extension == ".mcap" || extension == ".db3" ||
         (extension == ".zstd" && (inner == ".mcap" || inner == ".db3"));
}

std::vector<std::unique_ptr<MessageSource>> openRosbag2(const std::string& path) {
  std::vector<std::unique_ptr<MessageSource>> sources;
  if (!fs::is_directory(path)) {
    sources.push_back(openStorageFile(path));
    return sources;
  }
  const std::string metadata_path = (fs::path(path) / "metadata.yaml").string();
  if (!fs::exists(metadata_path))
    throw Error(path + ": a folder without metadata.yaml, expected a rosbag2 bag (or give its .mcap / .db3 files)");
  std::vector<std::string> files;
  bool messagesCompressed = false;
  try {
    const YAML::Node info = YAML::LoadFile(metadata_path)["rosbag2_bagfile_information"];
    if (!info.IsMap()) throw Error(metadata_path + ": no rosbag2_bagfile_information map, expected rosbag2 metadata");
    // rosbag2's compression: each storage file zstd-compressed whole (file; named .zstd), or each message (message)
    const auto text = [&](const char* key) { return info[key] ? info[key].as<std::string>() : std::string(); };
    std::string mode = text("compression_mode");
    std::transform(mode.begin(), mode.end(), mode.begin(), [](unsigned char c) { return std::tolower(c); });
    const std::string format = text("compression_format");
    if (mode != "" && mode != "none" && mode != "file" && mode != "message")
      throw Error(metadata_path + ": compression_mode '" + mode + "', expected none, file or message");
    if ((mode == "file" || mode == "message") && format != "zstd")
      throw Error(metadata_path + ": compression_format '" + format + "', expected zstd (rosbag2's only one)");
    messagesCompressed = mode == "message";
    const YAML::Node paths = info["relative_file_paths"];
    if (!paths.IsSequence() || paths.size() == 0)
      throw Error(metadata_path + ": relative_file_paths is not a list of storage files");
    for (const YAML::Node& file : paths) files.push_back((fs::path(path) / file.as<std::string>()).string());
  } catch (const YAML::Exception& e) {
    throw Error(metadata_path + ": not valid rosbag2 metadata (" + e.msg + ")");
  }
  for (const std::string& file : files) {
    if (!fs::exists(file)) throw Error(metadata_path + ": relative_file_paths names " + file + ", which is missing");
    sources.push_back(messagesCompressed ? decompressingMessages(openStorageFile(file)) : openStorageFile(file));
  }
  return sources;
}

}  // namespace corimp::bag2
