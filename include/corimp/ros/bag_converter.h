#pragma once
// rosbag -> D4RL HDF5 in one streaming pass: joint states, effort commands, rewards and episode ends
// read from all bags merged in record-time order (BagReader for ROS 1 bags, corimp/bag2 for rosbag2 folders
// of MCAP or sqlite3 files: one chunk or row in memory at a time),
// resampled to a fixed rate, appended to a DatasetWriter chunk by chunk. Memory does not grow with
// the bags; the output appears only when done.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "corimp/data/progress_hooks.h"
#include "corimp/data/transitions.h"
#include "corimp/stream/converter_config.h"

namespace corimp {

/// \brief How far a conversion has got (reported about once a second).
struct ConversionProgress {
  std::int64_t messages = 0;        ///< messages read so far
  std::int64_t total_messages = 0;  ///< messages on the configured topics in the time window
  double elapsed_seconds = 0.0;
};

/// \brief What a finished conversion wrote and dropped (also in the output's metadata).
struct ConversionReport {
  std::int64_t messages = 0;
  std::int64_t rows = 0;
  std::int64_t episodes = 0;
  std::int64_t recordings = 0;            ///< bags recorded together count once; each starts new episodes
  std::int64_t dropped_samples = 0;       ///< grid points without a fresh observation
  std::int64_t stale_action_entries = 0;  ///< action entries written as missing (mask 0)
  std::int64_t missing_rewards = 0;       ///< rows whose reward topic was stale (reward 0)
  std::int64_t late_messages = 0;         ///< messages that came after their time had been sampled
  std::int64_t discarded_episodes = 0;    ///< episodes.whole_only: segments left out, not recorded whole
  std::int64_t discarded_rows = 0;        ///< their rows
  double seconds = 0.0;
  Metadata metadata;
};

/// \brief Converts a set of bags with one configuration; throws Error naming the bag, topic or key.
class BagConverter {
 public:
  /// Opens every bag (a ROS 1 .bag, a rosbag2 folder, or one .mcap / .db3 file) and checks that the configured topics
  /// exist with the expected types.
  BagConverter(ConverterConfig config, std::vector<std::string> bag_paths);
  ~BagConverter();
  BagConverter(const BagConverter&) = delete;
  BagConverter& operator=(const BagConverter&) = delete;

  /// Writes `output_path` (atomically); `progress` is told about once a second. Once it says stop (e.g.
  /// after a SIGINT), throws Error and leaves no file behind.
  ConversionReport convert(const std::string& output_path, const ProgressHooks<ConversionProgress>& progress = {});

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace corimp
