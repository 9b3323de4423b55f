# bag_to_hdf5 for the Franka Panda bags in ../shared/data/real (franka_panda_gpmpc_pih_*.bag): the measured
# torques on /franka_state_controller/joint_states (effort, Nm) become the actions, its positions and velocities
# the observations, one row per message. Minimal: scripts/real_replay.sh and test/ros/real_replay.test fit their
# models on it; every key not set here has converter.yaml's default.
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
# franka_state_controller publishes every 34.0 ms (29.4 Hz, header stamps within 0.3 ms of that): one sample per
# message, so row k is message k and next_observations the next message's state (imputer_node's s_{t+1}).
rate: 29.4
time_source: header
# 1.5 periods: a row whose message is lost is missing, not the previous message's torque.
stale_after: 0.051
# Each bag ends an episode (they are minutes apart): after 3 periods without a message, not converter.yaml's
# 0.5 s of held rows whose torques are all stale.
episodes:
  gap: 0.1
observations:
  joint_states_topic: /franka_state_controller/joint_states
actions:
  source: joint_state_effort
