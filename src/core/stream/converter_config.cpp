#include "corimp/stream/converter_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/data/yaml_reader.h"

namespace corimp {

const Choices<ActionSource>& inputTypeChoices() {
  static const Choices<ActionSource> choices = {{"float64", ActionSource::Float64Topics},
                                                {"float64_multi_array", ActionSource::Float64MultiArray},
                                                {"joint_state", ActionSource::JointStateEffort}};
  return choices;
}
namespace {

template <class Enum>
Enum parseChoice(const YamlReader& reader, const std::string& key, const std::string& text,
                 const Choices<Enum>& choices) {
  if (const Enum* value = findChoice(text, choices)) return *value;
  throw reader.error(key, "is '" + text + "', expected one of " + choiceNames(choices));
}

std::string replaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

void requirePositive(const YamlReader& reader, const std::string& key, double value) {
  if (!(value > 0.0)) throw reader.error(key, "must be positive, got " + std::to_string(value));
}

void requireNonNegative(const YamlReader& reader, const std::string& key, double value) {
  if (value < 0.0) throw reader.error(key, "must not be negative");
}

/// The list `key` has `count` `what`, which must be one per action joint.
void requireOnePerJoint(const YamlReader& actions, const std::string& key, std::size_t count, const std::string& what,
                        const std::vector<std::string>& action_joints) {
  if (count != action_joints.size())
    throw actions.error(key, "lists " + std::to_string(count) + " " + what + " for " +
                                 std::to_string(action_joints.size()) + " action joints");
}

}  // namespace

ConverterConfig parseConverterConfig(const std::string& yaml_text, const std::string& source) {
  ConverterConfig config;
  config.yaml_text = yaml_text;
  YamlReader top(YamlReader::load(yaml_text, source), source, "a converter");
  std::string interpolation = "zoh", time_source = "header";
  top.read("joints", config.joints);
  top.read("joints_by_index", config.joints_by_index);
  top.read("rate", config.rate);
  top.read("phase", config.phase);
  top.read("interpolation", interpolation);
  top.read("time_source", time_source);
  top.read("max_delay", config.max_delay);
  top.read("stale_after", config.stale_after);

  YamlReader window = top.section("window");
  window.read("start", config.window_start);
  window.read("duration", config.window_duration);
  window.rejectUnknownKeys();

  YamlReader observations = top.section("observations");
  observations.read("joint_states_topic", config.joint_states_topic);
  observations.read("positions", config.use_positions);
  observations.read("velocities", config.use_velocities);
  observations.read("exclude_positions", config.exclude_positions);
  observations.read("extra_topics", config.extra_observation_topics);
  observations.read("velocity_clip", config.velocity_clip);
  observations.rejectUnknownKeys();

  YamlReader actions = top.section("actions");
  std::string action_source = "float64", topic_pattern = "/{joint}/command";
  actions.read("source", action_source);
  actions.read("joints", config.action_joints);
  actions.read("topic_pattern", topic_pattern);
  actions.read("topics", config.action_topics);
  actions.read("joint_state_topic", config.action_joint_state_topic);
  actions.read("array_topic", config.action_array_topic);
  actions.read("effort_scale", config.effort_scale);
  actions.read("effort_limits", config.effort_limits);
  actions.rejectUnknownKeys();

  YamlReader rewards = top.section("rewards");
  std::string reward_source = "none";
  rewards.read("source", reward_source);
  rewards.read("topic", config.reward_topic);
  rewards.read("function", config.reward_function);
  rewards.read("root_x_joint", config.root_x_joint);
  rewards.rejectUnknownKeys();

  YamlReader episodes = top.section("episodes");
  episodes.read("end_topic", config.episode_end_topic);
  episodes.read("outcome_topic", config.episode_outcome_topic);
  episodes.read("gap", config.episode_gap);
  episodes.read("length", config.episode_length);
  episodes.read("whole_only", config.episode_whole_only);
  episodes.rejectUnknownKeys();

  YamlReader output = top.section("output");
  output.read("gzip", config.gzip_level);
  output.read("chunk_rows", config.chunk_rows);
  output.read("metadata", config.metadata);
  output.rejectUnknownKeys();
  top.rejectUnknownKeys();

  config.interpolation = parseChoice<Interpolation>(
      top, "interpolation", interpolation, {{"zoh", Interpolation::ZeroOrderHold}, {"linear", Interpolation::Linear}});
  config.time_source = parseChoice<TimeSource>(top, "time_source", time_source,
                                               {{"header", TimeSource::Header}, {"record", TimeSource::Record}});
  Choices<ActionSource> sources = inputTypeChoices();
  sources.emplace_back("joint_state_effort", ActionSource::JointStateEffort);  // the converter's first name for it
  config.action_source = parseChoice<ActionSource>(actions, "source", action_source, sources);
  config.reward_source = parseChoice<RewardSource>(rewards, "source", reward_source,
                                                   {{"none", RewardSource::None},
                                                    {"topic", RewardSource::Topic},
                                                    {"function", RewardSource::Function},
                                                    {"outcome", RewardSource::Outcome}});

  if (config.joints.empty()) throw top.error("joints", "must list the joint names (the observation order)");
  const auto is_joint = [&](const std::string& name) {
    return std::find(config.joints.begin(), config.joints.end(), name) != config.joints.end();
  };
  if (std::set<std::string>(config.joints.begin(), config.joints.end()).size() != config.joints.size())
    throw top.error("joints", "names a joint twice");
  if (!config.use_positions && !config.use_velocities && config.extra_observation_topics.empty())
    throw observations.error("positions",
                             "and 'velocities' are both off and no extra_topics are given: "
                             "observations would be empty");
  for (const std::string& name : config.exclude_positions)
    if (!is_joint(name))
      throw observations.error("exclude_positions", "names '" + name + "', which is not in 'joints'");
  requirePositive(top, "rate", config.rate);
  requirePositive(top, "stale_after", config.stale_after);
  if (!(config.phase >= 0.0 && config.phase < 1.0))
    throw top.error("phase",
                    "must be in [0, 1) (a fraction of the sample period), got " + std::to_string(config.phase));
  requirePositive(episodes, "gap", config.episode_gap);
  requireNonNegative(top, "max_delay", config.max_delay);
  requireNonNegative(observations, "velocity_clip", config.velocity_clip);
  if (config.window_start < 0.0 || config.window_duration < 0.0)
    throw window.error("start", "and 'window.duration' must not be negative");
  requireNonNegative(episodes, "length", static_cast<double>(config.episode_length));
  if (config.gzip_level < 0 || config.gzip_level > 9) throw output.error("gzip", "must be 0..9");
  requireNonNegative(output, "chunk_rows", static_cast<double>(config.chunk_rows));

  if (config.action_joints.empty()) config.action_joints = config.joints;
  if (config.action_source == ActionSource::Float64Topics) {
    if (config.action_topics.empty())
      for (const std::string& joint : config.action_joints)
        config.action_topics.push_back(replaceAll(topic_pattern, "{joint}", joint));
    requireOnePerJoint(actions, "topics", config.action_topics.size(), "topics", config.action_joints);
  } else {
    if (!config.action_topics.empty())
      throw actions.error("topics", config.action_source == ActionSource::JointStateEffort
                                        ? "is only used with source: float64 (the effort comes from joint_state_topic)"
                                        : "is only used with source: float64 (the efforts come from array_topic)");
    config.action_topics.clear();
  }
  if (config.action_source == ActionSource::JointStateEffort && config.action_joint_state_topic.empty())
    config.action_joint_state_topic = config.joint_states_topic;
  if (config.action_source == ActionSource::Float64MultiArray && config.action_array_topic.empty())
    throw actions.error("array_topic", "must be given with source: float64_multi_array (the group command topic)");
  if (config.action_source != ActionSource::Float64MultiArray && !config.action_array_topic.empty())
    throw actions.error("array_topic", "is only used with source: float64_multi_array");
  if (!config.effort_scale.empty()) {
    if (config.action_source != ActionSource::JointStateEffort)
      throw actions.error("effort_scale", "is only used with source: joint_state_effort");
    requireOnePerJoint(actions, "effort_scale", config.effort_scale.size(), "scales", config.action_joints);
    for (double scale : config.effort_scale)
      if (!(scale != 0.0 && std::isfinite(scale))) throw actions.error("effort_scale", "must be finite and non-zero");
  }
  if (!config.effort_limits.empty()) {
    requireOnePerJoint(actions, "effort_limits", config.effort_limits.size(), "limits", config.action_joints);
    for (double limit : config.effort_limits)
      if (!(limit > 0.0 && std::isfinite(limit)))
        throw actions.error("effort_limits",
                            "must be positive and finite (|effort| <= limit), got " + std::to_string(limit));
  }
  if (config.reward_source == RewardSource::Topic && config.reward_topic.empty())
    throw rewards.error("topic", "must be given with source: topic");
  if (config.reward_source == RewardSource::Outcome && config.episode_outcome_topic.empty())
    throw rewards.error("source", "is 'outcome', which needs episodes.outcome_topic");
  if (config.episode_whole_only && config.episode_end_topic.empty() && config.episode_outcome_topic.empty())
    throw episodes.error("whole_only", "needs episodes.end_topic or episodes.outcome_topic (what ends an episode)");
  if (!config.episode_end_topic.empty() && !config.episode_outcome_topic.empty())
    throw episodes.error("end_topic", "and 'episodes.outcome_topic' both end episodes: give one");
  // The function's name is checked where the reward is built (the sim layer knows the tasks).
  if (config.reward_source == RewardSource::Function) {
    if (!is_joint(config.root_x_joint))
      throw rewards.error("root_x_joint", "is '" + config.root_x_joint + "', which is not in 'joints'");
    if (!config.use_positions)
      throw rewards.error("function", "needs observations.positions: true (it differentiates root x)");
  }
  return config;
}

ConverterConfig loadConverterConfig(const std::string& path) {
  std::ifstream stream(path);
  if (!stream) throw Error(path + ": cannot open converter config");
  std::stringstream text;
  text << stream.rdbuf();
  return parseConverterConfig(text.str(), path);
}

const char* toString(Interpolation interpolation) { return interpolation == Interpolation::Linear ? "linear" : "zoh"; }

const char* toString(TimeSource time_source) { return time_source == TimeSource::Record ? "record" : "header"; }

}  // namespace corimp
