#pragma once
// Resampled grid samples -> D4RL rows, appended to a DatasetWriter block by block: the last stage of
// the rosbag converter, without ROS.

#include <cstdint>
#include <functional>
#include <vector>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/converter_layout.h"
#include "corimp/stream/resampler.h"

namespace corimp {

/// The reward of the row from `before` to `after` under its actions (`mask` 0 = missing), for rewards
/// computed from the stream instead of read from a channel (rewards.source: function).
using StepReward = std::function<double(const GridSample& before, const GridSample& after, const float* actions,
                                        const std::uint8_t* mask)>;

/// \brief Turns consecutive grid samples of a segment into D4RL rows and appends them in blocks.
///
/// Row i is (sample i, action at sample i, reward, sample i+1). The last row of a block stays in
/// memory until the next row arrives, because an episode end may still mark it terminal or timeout;
/// with episodes.whole_only, all rows of the open segment do, until its end says whether it is kept.
class TransitionAssembler : public SampleSink {
 public:
  /// `reward` gives the rewards when the layout has no reward channel; without either they are 0.
  TransitionAssembler(const ConverterConfig& config, const ChannelLayout& layout, DatasetWriter& writer,
                      StepReward reward = {});

  void sample(const GridSample& sample) override;
  void endSegment(bool terminal, bool episode_end) override;
  /// the next samples come from another recording: its first segment starts an episode, as the data's first does
  void startRecording() { segmentStartsEpisode_ = true; }
  /// appends the rows still held
  void flush();

  std::int64_t rows() const { return rows_; }
  std::int64_t episodes() const { return episodes_; }
  std::int64_t missingRewards() const { return missingRewards_; }
  std::int64_t discardedEpisodes() const { return discardedEpisodes_; }
  std::int64_t discardedRows() const { return discardedRows_; }
  /// action entries written as missing, per action joint
  const std::vector<std::int64_t>& staleEntries() const { return staleEntries_; }

 private:
  static constexpr Eigen::Index kBlockRows = 4096;

  /// rows [begin, begin + rows) of `from` at the top of a new block of `capacity` rows
  Transitions copyRows(const Transitions& from, Eigen::Index begin, Eigen::Index rows, Eigen::Index capacity) const;
  /// The block is full: append its final rows, keep the undecided ones (growing the block if they fill it).
  void makeRoom();
  void append(const Transitions& rows);
  void addRow(const GridSample& before, const GridSample& after);

  const ChannelLayout& layout_;
  DatasetWriter& writer_;
  StepReward reward_;
  TransitionsShape shape_;
  std::int64_t episodeLength_;
  bool wholeOnly_;
  bool segmentStartsEpisode_ = true;  ///< the open segment began at the data's start or an episode end
  bool segmentIncomplete_ = false;    ///< one of its rows has a stale action entry or a missing reward
  std::int64_t discardedEpisodes_ = 0;
  std::int64_t discardedRows_ = 0;
  Transitions block_;
  Eigen::Index blockRows_ = 0;
  GridSample previous_;
  bool havePrevious_ = false;
  std::int64_t segmentRows_ = 0;
  std::int64_t episodeRows_ = 0;
  std::int64_t rows_ = 0;
  std::int64_t episodes_ = 0;
  std::int64_t missingRewards_ = 0;
  std::vector<std::int64_t> staleEntries_;
};

}  // namespace corimp
