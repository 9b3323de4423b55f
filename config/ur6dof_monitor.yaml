# repair_monitor for launch/real_replay.launch: the 6-DoF arm's repaired efforts against channel_dropper's truth
# JointState (nameless, read in the order of `joints`), paired by header stamp. Every key is documented in
# config/monitor.yaml.
joints: [joint0, joint1, joint2, joint3, joint4, joint5]
joints_by_index: true
truth_type: joint_state
truth_state_topic: truth/joint_states
repaired_topic: repaired_effort
print_period: 5.0
output_file: ""
