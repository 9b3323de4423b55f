#pragma once
// What bag_to_hdf5 reads from config/converter.yaml: which topics make the observations, actions,
// rewards and episode ends, and how they are resampled. Every key has a default in code; the YAML
// template documents each one.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "corimp/data/text.h"
#include "corimp/stream/resampler.h"

namespace corimp {

/// \brief Which clock places a message on the sample grid.
enum class TimeSource {
  Header,  ///< header.stamp (topics without a header, such as std_msgs/Float64, use record time)
  Record,  ///< the time rosbag record received the message
};

/// \brief Where the actions come from.
enum class ActionSource {
  Float64Topics,     ///< one std_msgs/Float64 topic per joint (ros_control's /<controller>/command)
  JointStateEffort,  ///< the `effort` field of a sensor_msgs/JointState topic
  /// one std_msgs/Float64MultiArray topic, a message per step for every joint (ros_control's
  /// JointGroupEffortController), read by GroupCommand
  Float64MultiArray,
};

/// The live nodes' names of the action sources (imputer_node's and channel_dropper_node's input_type,
/// fault_driver's output_type): float64, float64_multi_array, joint_state. A converter config's `actions.source`
/// calls the last joint_state_effort, and takes both.
const Choices<ActionSource>& inputTypeChoices();

/// \brief Where the rewards come from.
enum class RewardSource {
  None,      ///< every reward is 0
  Topic,     ///< a std_msgs/Float64 topic
  Function,  ///< the Gym reward of one of our sim envs, computed from the resampled joints
  Outcome,   ///< the `reward` of the corimp/StepOutcome messages on episode_outcome_topic
};

/// \brief The converter's whole configuration, as loaded from YAML (times in seconds).
struct ConverterConfig {
  std::vector<std::string> joints;  ///< joint order of observations and infos/qpos, infos/qvel
  bool joints_by_index = false;     ///< a JointState without names holds `joints` / `action_joints` in order
  double rate = 100.0;              ///< output samples per second
  double phase = 0.0;               ///< the grid is t0 + (k + phase) / rate: 0.5 samples between regular messages
  Interpolation interpolation = Interpolation::ZeroOrderHold;
  TimeSource time_source = TimeSource::Header;
  double max_delay = 0.1;        ///< how far a header stamp may lag its record time (the reorder window)
  double stale_after = 0.05;     ///< an action or reward channel older than this at a sample is missing
  double window_start = 0.0;     ///< seconds after the start of the earliest bag
  double window_duration = 0.0;  ///< seconds; 0 = to the end of the bags

  std::string joint_states_topic = "/joint_states";
  bool use_positions = true;
  bool use_velocities = true;
  std::vector<std::string> exclude_positions;         ///< joints whose position is left out of observations
  std::vector<std::string> extra_observation_topics;  ///< std_msgs/Float64 topics appended to observations
  double velocity_clip = 0.0;  ///< observations clip velocities to ±this (Gym's Hopper, Walker2d: 10); 0 = none

  ActionSource action_source = ActionSource::Float64Topics;
  std::vector<std::string> action_joints;  ///< actuated joints in action order (default: joints)
  std::vector<std::string> action_topics;  ///< one per action joint (Float64Topics)
  std::string action_joint_state_topic;    ///< JointStateEffort source (default: joint_states_topic)
  std::string action_array_topic;          ///< Float64MultiArray source (required with it)
  std::vector<double> effort_scale;        ///< JointStateEffort: action = effort / scale, per action joint
  std::vector<double> effort_limits;       ///< per action joint, |effort| <= limit: metadata action_low, action_high

  RewardSource reward_source = RewardSource::None;
  std::string reward_topic;
  std::string reward_function;         ///< "halfcheetah", "hopper" or "walker2d"
  std::string root_x_joint = "rootx";  ///< the joint whose velocity the forward reward pays for

  std::string episode_end_topic;      ///< std_msgs/Bool: true = terminal, false = timeout; "" = none
  std::string episode_outcome_topic;  ///< corimp/StepOutcome: header-stamped rewards and episode ends; "" = none
  double episode_gap = 0.5;           ///< a joint-state gap longer than this ends the episode
  std::int64_t episode_length = 0;    ///< rows per episode (timeouts); 0 = no limit
  bool episode_whole_only = false;    ///< keep only episodes recorded whole (needs an episode-end topic)

  int gzip_level = 0;
  std::int64_t chunk_rows = 0;
  std::map<std::string, std::string> metadata;  ///< attributes added to the output's metadata as given

  std::string yaml_text;  ///< the configuration as given, for the output's provenance
};

/// Reads and validates a converter config; throws Error naming `path` and the key on bad input.
ConverterConfig loadConverterConfig(const std::string& path);

/// parses YAML text; `source` names it in error messages
ConverterConfig parseConverterConfig(const std::string& yaml_text, const std::string& source);

const char* toString(Interpolation interpolation);
const char* toString(TimeSource time_source);

}  // namespace corimp
