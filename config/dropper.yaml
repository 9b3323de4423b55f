# channel_dropper_node parameters (private namespace): fault injection between a robot (or sim_node) and
# imputer_node. Loaded by launch/sim_demo.launch with clear_params="true". A key the node does not read (a
# typo) is FATAL.

# Relayed joints, in the order the missing spec's dims refer to (dim j = joints[j]). Required.
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]

# true: a sensor_msgs/JointState without names (some arm drivers publish only the fields, e.g. ../shared/data/real's
# ur6dof bag) holds its fields in the order of `joints`, as bag_to_hdf5's joints_by_index reads it, and a dropped
# value goes out as NaN whatever drop_as says (the field's place names the joint). false: such a message holds none
# of them (an error line says so once). Defaults to false if unspecified.
joints_by_index: false

# "float64": one std_msgs/Float64 topic per joint (channel j's k-th message is step k of channel j);
# "float64_multi_array": one std_msgs/Float64MultiArray group command per step (read as imputer_node reads it,
# config/imputer.yaml effort_array_topic; a malformed one is not relayed, with an error line at most once a
# second); "joint_state": one sensor_msgs/JointState per step. Defaults to float64 if unspecified.
input_type: float64

# float64: input, relayed and ground-truth topics, one per joint. input_topics is required; output_topics
# defaults to dropped/<joint>/command and truth_topics to truth/<joint>/command if unspecified.
input_topics: [sim/bthigh_effort_controller/command, sim/bshin_effort_controller/command,
               sim/bfoot_effort_controller/command, sim/fthigh_effort_controller/command,
               sim/fshin_effort_controller/command, sim/ffoot_effort_controller/command]
output_topics: [input/bthigh_effort_controller/command, input/bshin_effort_controller/command,
                input/bfoot_effort_controller/command, input/fthigh_effort_controller/command,
                input/fshin_effort_controller/command, input/ffoot_effort_controller/command]
truth_topics: [truth/bthigh_effort_controller/command, truth/bshin_effort_controller/command,
               truth/bfoot_effort_controller/command, truth/fthigh_effort_controller/command,
               truth/fshin_effort_controller/command, truth/ffoot_effort_controller/command]

# joint_state: input, relayed and ground-truth JointState topics. Defaults to effort_states,
# dropped/effort_states and truth/effort_states if unspecified.
input_state_topic: effort_states
output_state_topic: dropped/effort_states
truth_state_topic: truth/effort_states

# float64_multi_array: input, relayed and ground-truth group command topics. A step without a drop is relayed as it
# came; one with drops goes out in the order of `joints` with NaN for the dropped values (drop_as nan), or labelled
# with only the kept joints, one dimension of size 1 each (drop_as omit). Defaults to effort_controller/command,
# dropped/effort_controller/command and truth/effort_controller/command if unspecified.
input_array_topic: effort_controller/command
output_array_topic: dropped/effort_controller/command
truth_array_topic: truth/effort_controller/command

# How a dropped value goes out: "omit" (Float64: not sent, so it goes stale; JointState: the joint is left
# out) or "nan" (sent as NaN). Defaults to omit if unspecified.
drop_as: omit

# The MissingSpec, as corrupt_dataset's flags: pattern block (all chosen dims drop together on a step, the
# paper's protocol), entry (each chosen dim independently) or burst (runs of mean length mean_burst steps);
# dims = how many dims to choose from the seed, or dim_list = which; rate = fraction of steps dropped.
# The mask is generateMask(spec, horizon, dims), the very mask corrupt_dataset would write for `horizon`
# rows; step k uses row k mod horizon (horizon x joints at most 100000000: the mask is drawn at start).
# Defaults: block, 0, [], 0.5, 10, 0, 1000000 if unspecified.
pattern: block
dims: 0
dim_list: [3, 4, 5]
rate: 0.3
mean_burst: 10.0
seed: 0
horizon: 1000000
