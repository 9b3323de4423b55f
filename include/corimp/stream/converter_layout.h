#pragma once
// How a converter config maps onto the resampler: one channel per quantity (joint position and velocity,
// extra observation, action, reward), and which channels make the observation columns.

#include <string>
#include <vector>

#include "corimp/data/state_layout.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/resampler.h"

namespace corimp {

/// \brief Which resampler channel holds which quantity.
struct ChannelLayout {
  std::vector<int> position;              ///< per joint; empty if positions are not read
  std::vector<int> velocity;              ///< per joint; empty if velocities are not read
  std::vector<int> extra;                 ///< per extra observation topic
  std::vector<int> action;                ///< per action joint
  int reward = -1;                        ///< the reward topic's channel
  StateLayout state;                      ///< the observation columns' layout
  std::vector<int> observation;           ///< the observation columns in order (channels)
  std::vector<double> observation_limit;  ///< per observation column: clipped to ±this (infinity: not clipped)
  std::vector<ChannelRole> roles;
  std::vector<std::string> names;  ///< per channel, for messages and metadata

  /// appends a channel; returns its index
  int add(ChannelRole role, std::string name);
};

/// The observation columns `config` asks for (observations.exclude_positions, velocity_clip, extra topics).
StateLayout converterStateLayout(const ConverterConfig& config);

/// The channels of `config`: positions and velocities of `joints`, extra topics, actions, reward.
ChannelLayout converterLayout(const ConverterConfig& config);

/// The resampler grid and staleness rules of `config` (rate, interpolation, stale_after, episodes.gap).
ResamplerSettings resamplerSettings(const ConverterConfig& config);

}  // namespace corimp
