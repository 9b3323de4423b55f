# bag_to_hdf5: how rosbag topics become a D4RL-layout dataset (observations, actions, rewards,
# terminals, timeouts, next_observations, action_mask, infos/qpos, infos/qvel, metadata).
#   bag_to_hdf5 a.bag b.bag -o out.hdf5 --config config/converter.yaml
# All bags given are read together in record-time order. Bags that overlap in record time, or follow each other
# within episodes.gap (one bag of states and one of commands, rosbag record --split parts), are one recording; each
# recording gets a grid of its own (t0 anew) and ends its last episode with a timeout, so the time between two
# recordings is neither sampled nor counted as dropped samples (metadata: recordings). Unknown keys are an error.
# This template converts the bags of launch/record_sim.launch (sim_node's HalfCheetah, config/sim.yaml) the way a
# robot's bags are converted: resampled, actions from the command topics (record time). For a dataset equal to
# what the env gives (make_dataset's), config/converter_sim_<env>.yaml read everything from header stamps.

# Joint names, in the order of the observation columns and of infos/qpos, infos/qvel. Required.
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]

# A sensor_msgs/JointState without names (some drivers publish bare arrays) is read by index: its position and
# velocity fields hold `joints` in order, its effort field `actions.joints` in order, and a field of another
# length is an error. Messages with names are still read by name. false: a nameless JointState is an error.
# Defaults to false if unspecified.
joints_by_index: false

# Output samples per second: every stream is resampled onto t0 + k / rate, t0 being the first time
# all observation channels have a value. Defaults to 100 if unspecified.
rate: 20.0

# Where the grid falls between t0 and t0 + 1 / rate, as a fraction of the period: the samples are
# t0 + (k + phase) / rate. For a topic published at `rate` with jitter, 0.5 samples mid-way between its messages,
# so that with zoh each row is one message (never one held twice because the next came a little late).
# Defaults to 0 if unspecified.
phase: 0.0

# zoh: the last message at or before the sample time. linear: interpolated between the messages
# around it, if they are at most stale_after apart (otherwise held). Defaults to zoh if unspecified.
interpolation: zoh

# header: sensor_msgs/JointState and corimp/StepOutcome header.stamp; record: the time rosbag record received
# the message. std_msgs/Float64 and std_msgs/Bool have no header: those topics always use record time, so with
# header, the publishers' clock must be the recorder's (both wall time, or both /clock).
# Defaults to header if unspecified.
time_source: header

# Seconds a header stamp may lag its record time; samples are made only once the recording is this
# far past them. Messages later than that are still used for later samples and counted as
# late_messages in the metadata. Ignored with time_source: record. Defaults to 0.1 if unspecified.
max_delay: 0.1

# Seconds after its last message that an action channel (or the reward topic) is still fresh. Older
# at a sample, the action is written as 0.0 with action_mask 0 (what the imputers repair). Set it to
# about 1.5 command periods. Defaults to 0.05 if unspecified.
stale_after: 0.075

window:
  # Seconds after the first message of the earliest bag where conversion starts (record time).
  # Defaults to 0 if unspecified.
  start: 0.0
  # Seconds to convert from window.start; 0 converts to the end. Defaults to 0 if unspecified.
  duration: 0.0

observations:
  # sensor_msgs/JointState topic with the joints' positions and velocities. Several publishers may
  # share it: a joint absent from one message keeps its last value. Defaults to /joint_states if unspecified.
  joint_states_topic: /joint_states
  # Put the joint positions in the observations. Defaults to true if unspecified.
  positions: true
  # Put the joint velocities in the observations (after all positions). Defaults to true if unspecified.
  velocities: true
  # Joints whose position is left out of the observations but kept in infos/qpos (Gym leaves out the
  # root x position: [rootx]). Defaults to [] if unspecified.
  exclude_positions: []
  # std_msgs/Float64 topics appended to the observations, in this order. Defaults to [] if unspecified.
  extra_topics: []
  # Clip the velocities in the observations to +-this (Gym's Hopper and Walker2d: 10); infos/qvel keeps them
  # unclipped. 0 = no clipping. Defaults to 0 if unspecified.
  velocity_clip: 0.0

actions:
  # float64: one std_msgs/Float64 effort command topic per joint (ros_control's /<controller>/command);
  # joint_state_effort: the effort field of a sensor_msgs/JointState topic, where an absent joint or
  # an empty effort field is missing at once; float64_multi_array: one std_msgs/Float64MultiArray group command
  # topic (ros_control's JointGroupEffortController), a message per step for every action joint at its record
  # time, in the order of actions.joints or labelled (one dimension of size 1 per value, labelled with its joint,
  # as imputer_node reads it): a NaN value, or a joint a shorter array or the labels leave out, is missing at
  # once; a longer array or a label that is no action joint is an error. Defaults to float64 if unspecified.
  source: float64
  # Actuated joints, in the order of the action columns. Defaults to joints if unspecified.
  joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]
  # Command topic of each action joint, {joint} replaced by its name (source: float64).
  # Defaults to /{joint}/command if unspecified.
  topic_pattern: /sim/{joint}_effort_controller/command
  # Explicit command topics, one per action joint, instead of topic_pattern. Defaults to [] if unspecified.
  topics: []
  # JointState topic whose effort field holds the actions (source: joint_state_effort).
  # Defaults to observations.joint_states_topic if unspecified.
  joint_state_topic: ""
  # The std_msgs/Float64MultiArray topic (source: float64_multi_array, which needs it). Defaults to "" if unspecified.
  array_topic: ""
  # source: joint_state_effort: action = effort / effort_scale, one per action joint (sim_node's efforts are
  # gear * action: the actuators' gears give the normalised actions back). Defaults to [] (no scaling) if unspecified.
  effort_scale: []
  # The largest |effort| of each action joint (its torque limit, in the effort's units): written to the output's
  # metadata as action_low and action_high (comma-separated, one per action dim, -limit and +limit, divided by
  # |effort_scale|), the bounds the imputers clamp repaired actions to. [] writes neither.
  # Defaults to [] if unspecified.
  effort_limits: []

rewards:
  # none: every reward is 0; topic: a std_msgs/Float64 topic, sampled at the row's next state (a
  # reward is published once its step is done), 0 where stale (counted as missing_rewards);
  # function: the Gym reward of one of our sim envs recomputed from the resampled joints,
  # forward_weight * d(root x)/dt + alive bonus - ctrl_cost * |clip(observed actions)|^2
  # (a missing action entry adds no control cost; it needs root_x_joint's position in joint_states);
  # outcome: the reward field of episodes.outcome_topic's messages, sampled like topic's (sim_node's own
  # reward, header-stamped). Defaults to none if unspecified.
  source: none
  # std_msgs/Float64 reward topic (source: topic). Defaults to "" if unspecified.
  topic: ""
  # halfcheetah, hopper or walker2d (source: function); actions.joints must match its actuators.
  # Defaults to "" if unspecified.
  function: ""
  # The joint whose velocity the forward reward pays for; must be in joints. Defaults to rootx if unspecified.
  root_x_joint: rootx

episodes:
  # std_msgs/Bool topic whose messages end the episode: true = terminal (the robot fell), false =
  # timeout (cut). Samples after it use only messages after it. "" = no such topic.
  # Defaults to "" if unspecified.
  end_topic: ""
  # corimp/StepOutcome topic (sim_node's outcome_topic) whose messages end the episode at their header
  # stamp when terminated or truncated: terminated alone = terminal, truncated (also with terminated) =
  # timeout, as D4RL marks a fall on the last allowed step. Not with end_topic. "" = no such topic.
  # Defaults to "" if unspecified.
  outcome_topic: ""
  # Seconds without a joint state (any observation channel) after which the episode ends; the rows
  # before it end with a timeout. Up to this age observations are held. Defaults to 0.5 if unspecified.
  gap: 0.5
  # Keep only the episodes recorded whole: from the start of the data or an episode end (end_topic or
  # outcome_topic, one of which it needs) to the next episode end, with no sample dropped, no stale action
  # entry and no missing reward in between. The others are left out (discarded_episodes, discarded_rows in
  # the metadata): a recorder that lost messages costs episodes, never rows stitched across the loss.
  # Defaults to false if unspecified.
  whole_only: false
  # Rows per episode: every length-th row of a stream is marked as a timeout (D4RL's 1000-step
  # episodes). 0 = episodes end only by end_topic, gap or the end of the data. Defaults to 0 if unspecified.
  length: 0

output:
  # gzip level of the HDF5 datasets, 0 = none (D4RL used gzip). Defaults to 0 if unspecified.
  gzip: 0
  # Rows per HDF5 chunk (rows are appended chunk by chunk); 0 = about 512 KiB per chunk.
  # Defaults to 0 if unspecified.
  chunk_rows: 0
  # Attributes added to the output's metadata as given, e.g. {env: hopper} so that dataset_info gives the
  # D4RL-normalised return; a key the converter writes itself (rows, episodes, ...) is an error.
  # Defaults to {} if unspecified.
  metadata: {}
