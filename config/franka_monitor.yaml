# repair_monitor for launch/real_replay.launch: the Franka's repaired torques against channel_dropper's truth
# JointState, paired by header stamp. Every key and its default is documented in config/monitor.yaml.
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
truth_type: joint_state
truth_state_topic: truth/joint_states
repaired_topic: repaired_effort
print_period: 5.0
output_file: ""
