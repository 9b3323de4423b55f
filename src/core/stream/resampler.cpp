#include "corimp/stream/resampler.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "corimp/data/error.h"

namespace corimp {
namespace {

constexpr TimeNs kNever = std::numeric_limits<TimeNs>::max();

}  // namespace

Resampler::Resampler(ResamplerSettings settings, std::vector<ChannelRole> roles)
    : settings_(settings), roles_(std::move(roles)), channels_(roles_.size()), missing_(roles_.size(), 0) {
  if (settings_.period <= 0) throw Error("resampler: the sample period must be positive");
  if (settings_.offset < 0 || settings_.offset >= settings_.period)
    throw Error("resampler: the grid offset must be in [0, period)");
  if (std::find(roles_.begin(), roles_.end(), ChannelRole::Required) == roles_.end())
    throw Error("resampler: at least one channel must be required (the observations)");
  sample_.values.resize(roles_.size());
  sample_.valid.resize(roles_.size());
}

void Resampler::push(int channel, TimeNs time, double value) {
  if (time <= boundary_) {  // recorded before an episode end already applied: belongs to the old episode
    ++lateMessages_;
    return;
  }
  if (time <= lastSampled_) ++lateMessages_;
  std::deque<Point>& points = channels_[channel];
  if (!points.empty() && time < points.back().time)
    throw Error("resampler: channel " + std::to_string(channel) + " goes back in time");
  if (!points.empty() && points.back().time == time)
    points.back().value = value;
  else
    points.push_back({time, value});
}

void Resampler::endEpisode(TimeNs time, bool terminal) {
  if (time <= lastSampled_) ++lateMessages_;
  episodeEnds_.push_back({time, terminal});
}

void Resampler::advance(TimeNs horizon, SampleSink& sink) {
  if (!gridStarted_ && !startGrid()) {
    // Nothing can be sampled yet; keep only what a grid starting after `horizon` could use.
    while (!episodeEnds_.empty() && episodeEnds_.front().time <= horizon) {
      applyEpisodeEnd(episodeEnds_.front(), sink);
      episodeEnds_.pop_front();
    }
    for (std::deque<Point>& points : channels_)
      while (points.size() >= 2 && points[1].time <= horizon) points.pop_front();
    return;
  }
  // Linear interpolation at t may use the first message after t, up to stale_after later.
  const TimeNs lookahead = settings_.interpolation == Interpolation::Linear ? settings_.stale_after : 0;
  emitUpTo(horizon - lookahead, sink);
}

void Resampler::finish(SampleSink& sink) {
  if (gridStarted_ || startGrid()) {
    // The data ends where the first required channel ends: nothing is extrapolated past it.
    TimeNs end = kNever;
    for (size_t c = 0; c < channels_.size(); ++c)
      if (roles_[c] == ChannelRole::Required)
        end = std::min(end, channels_[c].empty() ? t0_ - 1 : channels_[c].back().time);
    emitUpTo(end, sink);
  }
  // an end not yet applied is at the last sample: the data ends with its episode
  const bool episode_end = !episodeEnds_.empty();
  closeSegment(episode_end && episodeEnds_.front().terminal, episode_end, sink);
  episodeEnds_.clear();
}

std::int64_t Resampler::gridIndexAtOrAfter(TimeNs time) const {
  if (time <= t0_) return 0;
  return (time - t0_ + settings_.period - 1) / settings_.period;
}

bool Resampler::startGrid() {
  for (;;) {
    TimeNs start = std::numeric_limits<TimeNs>::min();
    for (size_t c = 0; c < channels_.size(); ++c) {
      if (roles_[c] != ChannelRole::Required) continue;
      if (channels_[c].empty()) return false;
      start = std::max(start, channels_[c].front().time);
    }
    start += settings_.offset;
    // An episode end before the start removes what was recorded before it; look again.
    if (!episodeEnds_.empty() && episodeEnds_.front().time < start) {
      boundary_ = std::max(boundary_, episodeEnds_.front().time);
      for (std::deque<Point>& points : channels_)
        while (!points.empty() && points.front().time <= boundary_) points.pop_front();
      episodeEnds_.pop_front();
      continue;
    }
    t0_ = start;
    nextK_ = 0;
    gridStarted_ = true;
    return true;
  }
}

void Resampler::emitUpTo(TimeNs limit, SampleSink& sink) {
  for (TimeNs t = gridTime(nextK_); t <= limit; t = gridTime(nextK_)) {
    while (!episodeEnds_.empty() && episodeEnds_.front().time < t) {
      applyEpisodeEnd(episodeEnds_.front(), sink);
      episodeEnds_.pop_front();
    }
    TimeNs retry_at = kNever;
    if (sampleAt(t, retry_at)) {
      segmentOpen_ = true;
      sink.sample(sample_);
      ++samples_;
      lastSampled_ = t;
      ++nextK_;
    } else {
      // A required channel is absent until retry_at at the earliest: skip the grid points before it.
      closeSegment(false, false, sink);
      const std::int64_t resume = gridIndexAtOrAfter(retry_at == kNever ? limit + 1 : retry_at);
      const std::int64_t next = std::max(nextK_ + 1, resume);
      droppedSamples_ += next - nextK_;
      nextK_ = next;
    }
    // Grid points only move forward: keep the last message at or before t and everything after it.
    for (std::deque<Point>& points : channels_)
      while (points.size() >= 2 && points[1].time <= t) points.pop_front();
  }
}

void Resampler::applyEpisodeEnd(const EpisodeEnd& end, SampleSink& sink) {
  closeSegment(end.terminal, true, sink);
  boundary_ = std::max(boundary_, end.time);
  for (std::deque<Point>& points : channels_)
    while (!points.empty() && points.front().time <= boundary_) points.pop_front();
}

bool Resampler::sampleAt(TimeNs t, TimeNs& retry_at) {
  bool complete = true;
  bool first_absent = true;
  sample_.time = t;
  for (size_t c = 0; c < channels_.size(); ++c) {
    const std::deque<Point>& points = channels_[c];
    size_t after = 0;  // index of the first message after t
    while (after < points.size() && points[after].time <= t) ++after;
    const bool required = roles_[c] == ChannelRole::Required;
    const TimeNs max_age = required ? settings_.gap : settings_.stale_after;
    bool valid = false;
    double value = 0.0;
    if (after > 0) {
      const Point& last = points[after - 1];
      valid = t - last.time <= max_age && std::isfinite(last.value);
      value = last.value;
      if (valid && settings_.interpolation == Interpolation::Linear && after < points.size()) {
        const Point& next = points[after];
        // Interpolation never bridges a dropout: beyond stale_after the value is held instead.
        if (std::isfinite(next.value) && next.time - last.time <= settings_.stale_after)
          value = last.value + (next.value - last.value) * static_cast<double>(t - last.time) /
                                   static_cast<double>(next.time - last.time);
      }
    }
    sample_.valid[c] = valid ? 1 : 0;
    sample_.values[c] = valid ? value : 0.0;
    if (!valid && required) {
      complete = false;
      // The sample can come back only once every absent required channel has a newer message.
      const TimeNs comes_back = after < points.size() ? points[after].time : kNever;
      retry_at = first_absent ? comes_back : std::max(retry_at, comes_back);
      first_absent = false;
    }
  }
  if (complete)
    for (size_t c = 0; c < channels_.size(); ++c)
      if (!sample_.valid[c]) ++missing_[c];
  return complete;
}

void Resampler::closeSegment(bool terminal, bool episode_end, SampleSink& sink) {
  if (!segmentOpen_) return;
  segmentOpen_ = false;
  sink.endSegment(terminal, episode_end);
}

}  // namespace corimp
