# fault_driver_node parameters (private namespace): the robot of the live fault campaign
# (test/ros/fault_campaign.test, bench/fault_campaign.sh). It sends a rollout's efforts and states at `rate`
# and injects the faults of a plan drawn from `seed`; the campaign's scorer reads these same params to draw
# the same plan. A key the node does not read (a typo) is FATAL. Set for sim_node's HalfCheetah joints and
# config/imputer.yaml's topics.

# D4RL-layout file whose rows are sent, step s = row s mod rows: actions as the efforts, observations as the
# joint states (Gym's layout: the positions of context_joints less context_exclude_positions, then all their
# velocities). Required.
#dataset: /path/to/rollout.hdf5

# How the efforts go out: "float64" (one std_msgs/Float64 topic per joint, effort_topics) or "float64_multi_array"
# (one std_msgs/Float64MultiArray group command per step on effort_array_topic, the joints in `joints` order, as
# ros_control's JointGroupEffortController takes it). On an array a dropped channel is a NaN entry (drop_one, the
# witness channel of the other faults) or an entry left out under a labelled layout (drop_many), and a storm sends
# copies of the step's array. imputer_node's input_type must match. Defaults to float64 if unspecified.
output_type: float64

# Joints (the dataset's action dims, in order) and one std_msgs/Float64 topic per joint: imputer_node's
# effort_topics. Required (effort_topics only for output_type float64).
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]
effort_topics: [input/bthigh_effort_controller/command, input/bshin_effort_controller/command,
                input/bfoot_effort_controller/command, input/fthigh_effort_controller/command,
                input/fshin_effort_controller/command, input/ffoot_effort_controller/command]
# output_type float64_multi_array: the group command topic (imputer_node's effort_array_topic). Defaults to
# effort_controller/command if unspecified.
effort_array_topic: effort_controller/command

# sensor_msgs/JointState topic the states go out on, before each step's commands (imputer_node's
# context_topic); "" = none. Defaults to joint_states if unspecified.
context_topic: joint_states
# Joints of the JointState, and those whose position the observation leaves out (sent as 0). Default to [].
context_joints: [rootx, rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot]
context_exclude_positions: [rootx]

# std_msgs/UInt64MultiArray topic logging each step sent: (step, steady ns after its last command, finite values
# sent to a connected subscriber), ten steps to a message. Defaults to fault_campaign/sent if unspecified.
sent_topic: fault_campaign/sent

# Control rate in Hz (steps per second of the steady clock). Defaults to 1000 if unspecified.
rate: 1000.0

# Seconds of the steady clock (CLOCK_MONOTONIC) at which step 0 is due: the campaign sets it, so a restarted
# driver resumes at the step due. 0 = one second after start. Defaults to 0 if unspecified.
start_time: 0.0

# Storm: how many messages the storming topic gets per step (spread over the period). Defaults to 10.
storm_factor: 10

# ---- the plan (FaultPlanConfig), in steps ----
# Seed of the plan: fault kinds, lengths, gaps, channels. Defaults to 0 if unspecified.
seed: 0
# Campaign length; the campaign sets it from its `seconds`. Defaults to 0 (no plan: FATAL) if unspecified.
steps: 0
# Kinds drawn from, in rounds (each kind once per round, in a random order, so a short run sees every one): drop_one, drop_many, nan_burst, inf_burst, publisher_restart, state_pause, storm,
# out_of_order_stamps, duplicate_stamps. Defaults to all of them if unspecified.
faults: [drop_one, drop_many, nan_burst, inf_burst, publisher_restart, state_pause, storm, out_of_order_stamps,
         duplicate_stamps]
# Clean steps before the first fault. Defaults to 1000 if unspecified.
warmup: 1000
# A fault lasts uniform [min_length, max_length] steps, then [min_gap, max_gap] clean steps follow (long enough
# for a 0.1 s /diagnostics status to see the recovery). Defaults: 20, 200, 300, 600 if unspecified.
min_length: 20
max_length: 200
min_gap: 300
max_gap: 600
# publisher_restart: the driver stays dead uniform [restart_min_down, restart_max_down] steps, and restart_gap
# more clean steps follow (a new process takes a while to connect). Defaults: 200, 500, 2500 if unspecified.
restart_min_down: 200
restart_max_down: 500
restart_gap: 2500
# out_of_order_stamps: the re-sent state is this many steps old. Defaults to 20 if unspecified.
out_of_order_lag: 20
