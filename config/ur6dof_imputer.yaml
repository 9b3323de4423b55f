# imputer_node for launch/real_replay.launch: the 6-DoF arm's nameless /joint_state at 49.5 Hz (one message per
# 20.2 ms), through channel_dropper; positions but no velocities, so the model's context is the positions
# (bag_to_hdf5 with config/converter_ur6dof.yaml). Every key is documented in config/imputer.yaml.
joints: [joint0, joint1, joint2, joint3, joint4, joint5]
joints_by_index: true
input_type: joint_state
effort_state_topic: dropped/joint_states
context_topic: dropped/joint_states
context_mode: model
context_velocities: false  # the driver publishes none (config/converter_ur6dof.yaml: velocities: false)
rate: 49.5
# 0.5 / rate, 0.25 / rate and 3 / rate, as config/franka_imputer.yaml at its rate
stale_after: 0.0101
max_wait: 0.005
wait_window: 0.06
max_context_age: 0.06
stale_context_fallback: hold
queue_size: 4
diagnostics_period: 1.0
