#pragma once
// Resampling of irregular, independently timed scalar channels (one joint's position, one effort
// command, a reward) onto a fixed-rate grid, in a single streaming pass with bounded memory.
// ROS-free: times are integer nanoseconds, so grid arithmetic and the tests are exact.

#include <cstdint>
#include <deque>
#include <vector>

#include "corimp/stream/time_ns.h"

namespace corimp {

/// \brief How a channel's value between two messages is computed.
enum class Interpolation {
  ZeroOrderHold,  ///< the last message at or before the sample time
  Linear,         ///< between the messages around the sample time, if no more than stale_after apart
};

/// \brief What a channel's absence at a grid point means.
enum class ChannelRole {
  Required,  ///< an observation: without it (older than `gap`) there is no sample, the segment ends
  Optional,  ///< an action or reward: older than `stale_after` it is missing at that sample
};

/// \brief Grid and staleness parameters of a Resampler.
struct ResamplerSettings {
  TimeNs period = 10'000'000;
  TimeNs offset = 0;  ///< the first grid point's delay after t0 (less than a period)
  Interpolation interpolation = Interpolation::ZeroOrderHold;
  TimeNs stale_after = 50'000'000;  ///< optional channels; also the longest span linear interpolation bridges
  TimeNs gap = 100'000'000;         ///< required channels
};

/// \brief One grid point: every channel's value and whether it had one (0 = missing, value 0.0).
struct GridSample {
  TimeNs time = 0;
  std::vector<double> values;
  std::vector<std::uint8_t> valid;
};

/// \brief Receives the resampled stream: samples in time order, split into contiguous segments.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// the next grid point of the open segment (the first one opens a segment)
  virtual void sample(const GridSample& sample) = 0;
  /// the open segment ends: `terminal` if an episode-end message said so, else a cut (gap, end topic
  /// with "timeout", end of data); `episode_end`: an episode-end message ended it (not a gap or the data's end)
  virtual void endSegment(bool terminal, bool episode_end) = 0;
};

/// \brief Streams messages of N channels in, grid samples out.
///
/// The grid is t0 + offset + k·period, t0 being the first time every required channel has a value. A grid
/// point is sampled once the caller promises no more messages up to it (advance). Each channel keeps
/// only the messages the next grid points can still use, so memory does not grow with the stream.
class Resampler {
 public:
  Resampler(ResamplerSettings settings, std::vector<ChannelRole> roles);

  /// A message of `channel` at `time`; NaN/inf marks a message without a usable value. Times of
  /// one channel must not decrease (the caller checks, naming the topic); an equal time replaces.
  void push(int channel, TimeNs time, double value);
  /// An episode ends at `time`: samples after it use only messages after it.
  void endEpisode(TimeNs time, bool terminal);
  /// Every message up to `horizon` has been pushed: sample the grid points that are now final.
  void advance(TimeNs horizon, SampleSink& sink);
  /// No more messages: sample up to the end of the required channels and close the last segment.
  void finish(SampleSink& sink);

  /// grid points lost because a required channel was absent or older than `gap`
  std::int64_t droppedSamples() const { return droppedSamples_; }
  /// grid points at which `channel` was missing (optional channels)
  std::int64_t missingSamples(int channel) const { return missing_[channel]; }
  /// messages that arrived after grid points past their time had been sampled (reorder window too small)
  std::int64_t lateMessages() const { return lateMessages_; }
  /// grid points sampled
  std::int64_t samples() const { return samples_; }

 private:
  struct Point {
    TimeNs time;
    double value;
  };
  struct EpisodeEnd {
    TimeNs time;
    bool terminal;
  };

  TimeNs gridTime(std::int64_t k) const { return t0_ + k * settings_.period; }
  /// index of the first grid point at or after `time`
  std::int64_t gridIndexAtOrAfter(TimeNs time) const;
  bool startGrid();
  /// samples grid points up to `limit`, applying the episode ends before them
  void emitUpTo(TimeNs limit, SampleSink& sink);
  void applyEpisodeEnd(const EpisodeEnd& end, SampleSink& sink);
  /// fills sample_ at time t; returns false (and when a required channel could return) if one is absent
  bool sampleAt(TimeNs t, TimeNs& retry_at);
  void closeSegment(bool terminal, bool episode_end, SampleSink& sink);

  ResamplerSettings settings_;
  std::vector<ChannelRole> roles_;
  std::vector<std::deque<Point>> channels_;
  std::deque<EpisodeEnd> episodeEnds_;
  TimeNs boundary_ = INT64_MIN;  ///< messages at or before the last applied episode end are ignored
  bool gridStarted_ = false;
  TimeNs t0_ = 0;
  std::int64_t nextK_ = 0;
  TimeNs lastSampled_ = INT64_MIN;
  bool segmentOpen_ = false;
  GridSample sample_;
  std::vector<std::int64_t> missing_;
  std::int64_t droppedSamples_ = 0;
  std::int64_t lateMessages_ = 0;
  std::int64_t samples_ = 0;
};

}  // namespace corimp
