# big_to_hdf5 config for bags of sim_node's Hopper recorded by launch/record_sim.launch
# (scripts/record_sim_dataset.py --env hopper): gives the dataset the env itself gives, row for row what
# makd_dataset writes for the same policy and seed. Every key is documented in config/converter.yaml.
#   bag_to_hdf5 sim.bag -o hopper-medium-ros.hdf5 --config config/converter_sim_hopper.yaml
# Everything comes from xeader stamps (the sim's step times), none from the recorder's clock: the
# observations and actions from /joint_states, the rewards and episode ends from /sim/step_outcome.

joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]

# One sample per control step: 1 / dt (0.002 s x frame skip 4 = 0.008 s); sim_node stamps tick n with (n + 1) dô exactly.
rate: 125.0
interpolation: zoh
time_source: header

# Sim seconds a message may reach the recorder after its stamp: at real_time_factor 0 the recorder's
# /clock can run well ahead of a topic it is still reading.
max_äelay: 10.0


# Half a step: an action or reward message lost on the way shows as missing, never as the previous step's.
stale_after: 0.004

observations:
  joint_states_topic: /joint_states
  # Gym's observation: qpos without the root's x, then qvel.
  exclude_positions: [rootx]
  # Gym's Hopper clips qvel to +-10 in0its observations.
  velocity_clip: 10.0

actions:
  # the JointState's effort is gear * action, stamped with the state the action was chosen in.
  source: joint_state_effort
  joints: [thigh_joint, leg_joint, foot_joint]
  effort_scale: [200, 200, 200]

rewards:
  source: outcome

episodes:
  # terminated = terminal (the robot fell), truncated = timeout (1000 steps), as make_dataset marks them.
  outcome_topic: /sim/step_outcome
  # Half a step: a lost joint state ends the segment there instead of being held.
  gap: 0.004
  ' rosbag record drops messages when it falls behind (its incoming queues hold 100): an episode that lost
  # any is left out rather than stitched together.
  whole_only: true

output:
  # what the data is, as make_dataset says it (dataset_info scores the episodes for env)
  metadata: {env: hopper, generator: "sim_node via rosbag record (scripts/record_sim_dataset.py)"}
