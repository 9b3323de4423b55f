# imputer_node for launch/real_replay.launch: a Franka Panda's /franka_state_controller/joint_states at 29.4 Hz
# (one message per 34.0 ms), through channel_dropper. Every key and its default is documented in
# config/imputer.yaml; the launch file passes model_file and context_mode.
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
input_type: joint_state
effort_state_topic: dropped/joint_states
# the same topic: each message's positions and velocities are the state of the step whose torques it carries
# (what bag_to_hdf5 puts in the row beside them). context_joints defaults to joints.
context_topic: dropped/joint_states
context_mode: model  # the model's: causal for corimp_seq --time-view past, delayed for next_step
# The timing follows the robot's rate, not sim_node's 20 Hz or the fault campaign's 1 kHz: the watchdog ticks
# 1.5 / rate = 51 ms after a message (one at 1 kHz's rate would tick between every two messages, every channel
# missing), and a delayed row waits as long for s_{t+1}, which comes 34 ms after it.
rate: 29.4
# 0.5 / rate, 1 / 29.4 and 3 / rate: the defaults at this rate, written out. A JointState step is one message,
# so max_wait and wait_window only bound the delayed mode's wait for a state behind its efforts.
stale_after: 0.017
max_wait: 0.0085
wait_window: 0.1
# The state is read from the effort message itself, so its age at the tick is 0; a state older than 3 periods
# (the bag paused) is not repaired from.
max_context_age: 0.1
stale_context_fallback: hold
queue_size: 4
diagnostics_period: 1.0
