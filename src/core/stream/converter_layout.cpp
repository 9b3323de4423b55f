#include "corimp/stream/converter_layout.h"

#include <algorithm>
#include <limits>

namespace corimp {

int ChannelLayout::add(ChannelRole role, std::string name) {
  roles.push_back(role);
  names.push_back(std::move(name));
  return static_cast<int>(roles.size()) - 1;
}

StateLayout converterStateLayout(const ConverterConfig& config) {
  const double clip = config.velocity_clip > 0.0 ? config.velocity_clip : std::numeric_limits<double>::infinity();
  StateLayout state = makeStateLayout(config.joints, config.exclude_positions, clip, "observations");
  state.positions = config.use_positions;
  state.velocities = config.use_velocities;
  for (const std::string& topic : config.extra_observation_topics) state.extra.push_back("topic:" + topic);
  return state;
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

  // the observation columns in the state layout's order, each from the channel of its name
  layout.state = converterStateLayout(config);
  const std::vector<std::string> columns = layout.state.columnNames();
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const auto channel = std::find(layout.names.begin(), layout.names.end(), columns[c]);
    layout.observation.push_back(static_cast<int>(channel - layout.names.begin()));
    layout.observation_limit.push_back(layout.state.columnLimit(static_cast<Eigen::Index>(c)));
  }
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
