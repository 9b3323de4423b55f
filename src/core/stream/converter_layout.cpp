#include "corimp/stream/converter_layout.h"

#include <algorithm>
#include <limits>

namespace corimp {

int ChannelLayout::add(ChannelRole role, std::string name) {
  roles.push_back(role);
  names.push_back(std::move(name));
  return static_cast<int>(roles.size()) - 1;
}

ChannelLayout converterLayout(const ConverterConfig& config) {
  ChannelLayout layout;
  for (const std::string& joint : config.joints) {
    if (config.use_positions) layout.position.push_back(layout.add(ChannelRole::Required, "position:" + joint));
    if (config.use_velocities) layout.velocity.push_back(layout.add(ChannelRole::Required, "velocity:" + joint));
  }
  for (const std::string& topic : config.extra_observation_topics)
    layout.extra.push_back(layout.add(ChannelRole::Required, "topic:" + topic));
  for (const std::string& joint : config.action_joints)
    layout.action.push_back(layout.add(ChannelRole::Optional, "effort:" + joint));
  if (config.reward_source == RewardSource::Topic || config.reward_source == RewardSource::Outcome)
    layout.reward = layout.add(ChannelRole::Optional, "reward");

  for (size_t j = 0; j < layout.position.size(); ++j) {
    const auto& excluded = config.exclude_positions;
    if (std::find(excluded.begin(), excluded.end(), config.joints[j]) == excluded.end())
      layout.observation.push_back(layout.position[j]);
  }
  const double unclipped = std::numeric_limits<double>::infinity();
  layout.observation_limit.assign(layout.observation.size(), unclipped);
  layout.observation.insert(layout.observation.end(), layout.velocity.begin(), layout.velocity.end());
  layout.observation_limit.resize(layout.observation.size(),
                                  config.velocity_clip > 0.0 ? config.velocity_clip : unclipped);
  layout.observation.insert(layout.observation.end(), layout.extra.begin(), layout.extra.end());
  layout.observation_limit.resize(layout.observation.size(), unclipped);
  return layout;
}

ResamplerSettings resamplerSettings(const ConverterConfig& config) {
  ResamplerSettings settings;
  settings.period = nanoseconds(1.0 / config.rate);
  settings.offset = std::min(nanoseconds(config.phase / config.rate), settings.period - 1);
  settings.interpolation = config.interpolation;
  settings.stale_after = nanoseconds(config.stale_after);
  settings.gap = nanoseconds(config.episode_gap);
  return settings;
}

}  // namespace corimp
