# imputer_node parameters (private namespace). Loaded by launch/live_repair.launch and launch/sim_demo.launch
# with clear_params="true". A key the node does not read (a typo) is FATAL. The values below are set for
# sim_node's HalfCheetah; on a robot, change joints, topics, rate and model_file.

# Model file written by `impute_dataset ... --method <m> --model-out FILE` (any saved imputer; every method
# repairs without allocating per tick, KNN after building its search trees at start-up). Required: the node
# exits with a FATAL line if unset or unreadable. The launch files pass it as the `model_file` arg.
# Per-tick cost with 1M training rows (bench/RESULTS.md): CORIMP ~60 us, MICE ~1 us; KNN 0.1-0.5 ms for 6
# channels but 0.6-10 ms for 12, too slow for 1 kHz there (fit KNN on fewer rows, or use CORIMP).
#model_file: /path/to/model.h5

# Joint names in the model's channel (action dim) order. If the model file has a "joint_names" attribute, this
# list must equal it; otherwise its length must be the model's action dim. Required.
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]

# true: a sensor_msgs/JointState without names (some arm drivers publish only the fields, e.g. ../shared/data/real's
# ur6dof bag) holds the efforts in the order of `joints` and the context in that of `context_joints`, as
# bag_to_hdf5's joints_by_index reads it. false: such a message holds none of them (an error line says so once).
# Defaults to false if unspecified.
joints_by_index: false

# Where the efforts come from: "float64" (one std_msgs/Float64 topic per joint, as ros_control's
# /<controller>/command), "float64_multi_array" (one std_msgs/Float64MultiArray per step for every joint, as
# ros_control's JointGroupEffortController takes) or "joint_state" (the effort field of one sensor_msgs/JointState
# topic, by joint name). Defaults to float64 if unspecified.
input_type: float64

# input_type float64: one input topic per joint, in the order of `joints`. Required for float64 (empty = FATAL).
effort_topics: [input/bthigh_effort_controller/command, input/bshin_effort_controller/command,
                input/bfoot_effort_controller/command, input/fthigh_effort_controller/command,
                input/fshin_effort_controller/command, input/ffoot_effort_controller/command]

# input_type joint_state: the JointState topic whose effort field is read. A joint missing from a message (or
# without an effort entry) is missing for that tick. Defaults to effort_states if unspecified.
effort_state_topic: effort_states

# input_type float64_multi_array: the group command topic. A message holds the joints in the order of `joints`
# (layout.dim empty, or one dimension describing the array), or labelled: one dimension of size 1 per value, its
# label the joint's name (what channel_dropper_node writes when it omits values). A NaN/inf value, a joint past the
# end of a shorter array, or one no label names is missing for that step. A message longer than `joints`, or
# labelling a joint not in it, is dropped with an error line (at most one a diagnostics_period) and counted as
# "bad group commands" on /diagnostics. Each message is a step (it waits only for a live context's state, up to
# max_wait), except a copy of the last one (the same values and missing joints) within half a control period: a
# sender repeating itself, counted as "repeated group commands". Defaults to effort_controller/command if unspecified.
effort_array_topic: effort_controller/command

# Optional state context for models that take one (corimp_ctx; the others ignore it): a JointState topic (e.g.
# joint_states). A state row is bag_to_hdf5's observation layout: the positions of context_joints less
# context_exclude_positions, then the velocities of all context_joints (a joint or value a message lacks, or NaN,
# keeps its last value, as in bag_to_hdf5; 0 before any). The state of a step must arrive before its efforts
# (sim_node publishes it before the commands; a controller reads its state before it commands). With input_type
# joint_state, context_topic may be effort_state_topic itself (a robot's joint_states: position, velocity and
# effort in one message): each message's own positions and velocities are then its step's state, read before its
# efforts. Empty = none. Defaults to "" if unspecified.
context_topic: ""

# What a corimp_ctx model sees of the state, and when a tick's repaired row goes out. The model must have been
# fitted with the matching impute_dataset / train_imputer_node `--context` on that state layout (a converted bag
# with the same joints, or make_dataset's data with the joints below); the node exits with a FATAL line if the
# model's context width is not the mode's.
# - causal: the latest state s_t when the tick's efforts are complete; published at once. Model: --context state
#   (one state row wide). The state says little about the action chosen in it (sim demo: RMSE 0.27 vs zero-fill 0.75).
# - delayed: the transition (s_t, s_{t+1}); the row waits for the next message on context_topic and is published
#   when it arrives, one control period late, stamped as its tick (see repaired_topic). Model: --context transition (two state
#   rows wide; the transition nearly fixes the action it came from). For logging and recording, not for a
#   controller that needs the command now. s_t is the latest state if it is at most stale_after old at the tick,
#   or else the next one if it comes within max_wait after the tick (a state overtaken by its efforts); s_{t+1} is
#   the state after s_t. A row without them (a state lost, or later than that, or none yet) is published with its
#   missing channels holding their last value (a fallback, counted in /diagnostics), at the latest 1.5/rate after
#   its tick. Needs context_topic.
#   With corimp_seq fitted with --time-view next_step (one state row wide, like causal) the row waits instead for the
#   next tick, and the model also reads that step's efforts and state; a row whose next tick has not come 1.5/rate
#   after its own is repaired from the past alone.
# - model: the mode the model was fitted for — delayed for --context transition and corimp_seq --time-view
#   next_step, causal otherwise — so the fit's words (impute_dataset --context, --time-view) decide, and a model
#   cannot meet a mode it was not made for.
# Defaults to model if unspecified.
context_mode: model

# causal mode: a tick whose latest state on context_topic is older than max_context_age (s, ROS time) is not repaired
# from that state (the robot has moved on: in the live fault campaign, repairs from a paused or lost state were worse
# than zero-fill). Its missing channels get stale_context_fallback instead — zero (0.0), hold (their last observed
# value), or model (the repair from the old state all the same) — and the tick counts as a fallback ("fallback
# ticks stale context" in /diagnostics). 0 = any age. Before the first state the model repairs with a zero context.
# The delayed mode has its own rule (a row without a transition holds). Defaults to wait_window and zero if
# unspecified.
max_context_age: 0.15
stale_context_fallback: zero

# Models that give each filled entry a standard deviation (corimp_ctx fitted with --uncertainty gaussian) publish it
# in RepairedEffort.std. A filled entry whose standard deviation (action units) exceeds max_std is replaced by the
# high_std_fallback value — hold (its last observed value) or zero (0.0) — and counts as a fallback (its imputed
# flag stays set; /diagnostics counts it under "fallback ticks" and "fallback ticks max_std"). 0 = off. max_std
# above 0 with a model that gives no standard deviations is FATAL. Defaults to 0 and hold if unspecified.
max_std: 0.0
high_std_fallback: hold
# Joints whose state forms the context, in column order. Here sim_node's HalfCheetah with its root, which makes
# the context the env's observation (what `impute_dataset --context state` fits on for make_dataset's data).
# Defaults to `joints` if unspecified.
context_joints: [rootx, rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot]
# context_joints whose position is left out (Gym leaves out the root x position). Defaults to [] if unspecified.
context_exclude_positions: [rootx]
# The state row's velocities are clipped to +-this (Gym's Hopper and Walker2d clip at 10, bag_to_hdf5's
# observations.velocity_clip). A model records the layout of the states it was fitted on (make_dataset's env, a
# converted bag's config): unset, the node takes the model's clip; the joints, excluded positions and clip must
# then be the model's, or the node stops with a FATAL line naming the first column that differs.
# Defaults to the model's (none for a model that records no layout) if unspecified.
# context_velocity_clip: 10.0
# false: the state row is the positions only, for a robot whose JointState carries no velocities (bag_to_hdf5's
# observations.velocities: false; the model's layout must say the same). Defaults to true if unspecified.
context_velocities: true

# Outputs: corimp/RepairedEffort (values + observed/imputed flags + std + model id), a sensor_msgs/JointState with
# the repaired efforts, one std_msgs/Float64 per joint and one std_msgs/Float64MultiArray of every joint in the
# order of `joints` (no layout), so the node can sit in front of effort or group effort controllers unchanged. The first two carry the header stamp of the input step they repair (input_type
# joint_state: the input JointState's stamp, so a replay is matched to its source by stamp, on sim time or not;
# float64, which has none, and a tick without input: the tick's ROS time).
# Defaults: repaired_effort, repaired_joint_states, repaired/<joint>/command,
# repaired/effort_controller/command.
repaired_topic: repaired_effort
repaired_joint_state_topic: repaired_joint_states
output_command_topics: [bthigh_effort_controller/command, bshin_effort_controller/command,
                        bfoot_effort_controller/command, fthigh_effort_controller/command,
                        fshin_effort_controller/command, ffoot_effort_controller/command]
output_array_topic: repaired/effort_controller/command

# Control rate the inputs arrive at, in Hz (HalfCheetah: 20). If nothing arrives for 1.5/rate the node ticks
# on its own (every channel then stale), so a dead link still yields repaired commands; before the first
# input ever arrives it publishes nothing. Defaults to 100 if unspecified.
rate: 20.0

# A channel is missing at a tick if nothing arrived from it since the last tick and its last message is older
# than this many seconds (or its value is NaN/inf, or it is absent). Keep it between max_wait and 1/rate: at a
# tick a dropped channel's last value is at least 1/rate old. One that arrived since the last tick counts
# however old (a sender preempted between two joints spreads a step over more than this). Defaults to
# 0.5/rate if unspecified.
stale_after: 0.04

# Float64 input: after the first message of a step, wait at most this long (s, wall clock, also under
# use_sim_time: it is the transport's jitter) for the other live channels before ticking without them (the
# latency of a step with a dropped channel). 10 ms tolerates a loaded
# machine scheduling sim, dropper and imputer apart. Defaults to 0.25/rate if unspecified.
max_wait: 0.01

# Float64 input: a channel heard from within this many seconds is waited for (up to max_wait) at each step;
# one silent for longer (a dead link) is not, so the others tick at once. Several periods, so a channel that
# comes back after a short drop-out is waited for again right away. Defaults to 3/rate if unspecified.
wait_window: 0.15

# Subscriber queue size per input topic, and the node's own queue of values per channel that no tick has taken
# yet (each tick takes one per channel). A sender catching up after a late cycle sends two steps within
# microseconds, and a node descheduled for a few periods finds several waiting: with 4, it ticks each of them
# in order (1 would keep only the newest: 0.5% of the steps lost at 1 kHz in the fault campaign). More lets
# the node replay a longer backlog, later. The context topic's is at least 10: the node drops a context
# message stamped before the newest itself, which it can only do if it sees both. Defaults to 4 if
# unspecified.
queue_size: 4

# Period (s, wall clock) of the /diagnostics status: ticks, fallback ticks, latency mean/max since the last
# status, per-joint drop rate since start. Its message says what happened since the last status (WARN if
# anything did): channels missing and why, ticks without input, a storm (a topic sending more than two
# messages a tick: only its newest value counts, and its messages neither begin nor complete a step), a stale
# context, context messages stamped before the newest (ignored) or alike, the clock going back (receipt times
# and deadlines start over).
# Defaults to 1.0 if unspecified.
diagnostics_period: 1.0

# Written into RepairedEffort.model_id. Defaults to the model_file path if unspecified.
#model_id: halfcheetah-corimp
