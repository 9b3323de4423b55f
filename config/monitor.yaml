# repair_monitor parameters (private namespace): the live repair's RMSE against the dropper's ground truth.
# Loaded by launch/sim_demo.launch with clear_params="true" (and by test/ros/sim_demo.test, under ~monitor,
# for the monitor inside the test). The values below are set for sim_node's HalfCheetah and config/dropper.yaml.

# Joint names in imputer_node's order (RepairedEffort.name must equal this list; other messages are ignored
# with a warning). Required.
joints: [bthigh, bshin, bfoot, fthigh, fshin, ffoot]

# A sensor_msgs/JointState without names (some arm drivers publish only the fields, e.g. ../shared/data/real's
# ur6dof bag) holds the truth in the order of `joints` when this is true, as bag_to_hdf5's joints_by_index reads it;
# when false such a message holds none of them. Defaults to false if unspecified.
joints_by_index: false

# Where the truth comes from: "float64" (channel_dropper's per-joint truth topics; no stamp, so a repaired message
# is paired with the truth received within match_window of its stamp) or "joint_state" (channel_dropper's truth
# JointState; a repaired message is paired with the truth of the same header stamp, which imputer_node copies
# from the input it repairs: exact, on sim time or not). Defaults to float64 if unspecified.
truth_type: float64

# truth_type joint_state: channel_dropper's truth_state_topic. Defaults to truth/effort_states if unspecified.
truth_state_topic: truth/effort_states

# truth_type float64: one std_msgs/Float64 truth topic per joint, in the order of `joints`: channel_dropper's
# truth_topics. Defaults to truth/<joint>/command if unspecified.
truth_topics: [truth/bthigh_effort_controller/command, truth/bshin_effort_controller/command,
               truth/bfoot_effort_controller/command, truth/fthigh_effort_controller/command,
               truth/fshin_effort_controller/command, truth/ffoot_effort_controller/command]

# imputer_node's corimp/RepairedEffort topic. Defaults to repaired_effort if unspecified.
repaired_topic: repaired_effort

# Seconds (wall clock) between the tables printed on stdout; a last one is printed on shutdown. The launch
# file's `print_period` arg overrides it. Defaults to 5.0 if unspecified.
print_period: 5.0

# truth_type float64: seconds that pair a repaired message with the truth of its step: the newest truth received no later than
# the message's stamp + match_window. Must lie between imputer_node's max_wait and the step period minus
# max_wait (HalfCheetah at 20 Hz, max_wait 0.01: between 0.01 and 0.04). Defaults to 0.02 if unspecified.
match_window: 0.02

# File written on shutdown with the final numbers: JSON if it ends in .json, else CSV; "" = none. The launch
# file's `monitor_output` arg overrides it. Defaults to "" if unspecified.
output_file: ""
