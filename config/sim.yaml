# sim_node parameters (private namespace): a MuJoCo locomotion env publishing what a ros_control robot would.
# Loaded by launch/sim_demo.launch with clear_params="true". A key the node does not read (a typo) is FATAL.

# halfcheetah, hopper or walker2d (our MJCF models, Gym v3 dynamics). Defaults to halfcheetah if unspecified.
env: halfcheetah

# The actor: a policy file written by train_agent (e.g. $(find corimp)/policies/halfcheetah-medium.h5; it must
# fit `env`), or "scripted": the built-in gait a_j(t) = clip(gait_amplitude * sin(2 pi gait_frequency t +
# 2 pi j / A) + N(0, gait_noise^2), -1, 1) — periodic and correlated across joints, NOT a trained policy. The
# repair model must be trained on the same actor's rollouts (scripts/make_demo_model.sh); scripts/sim_demo.sh
# overrides this with a policy file (launch arg `policy`). Defaults to scripted if unspecified.
policy: scripted

# Policy files: "stochastic" (sampled actions, as D4RL collected its datasets) or "deterministic" (the
# distribution's mode). Defaults to stochastic if unspecified.
action_mode: stochastic

# Built-in gait only:
gait_frequency: 1.5   # Hz of sim time. Defaults to 1.5 if unspecified.
gait_amplitude: 0.8   # Defaults to 0.8 if unspecified.
gait_noise: 0.05      # std of the per-step action noise. Defaults to 0.05 if unspecified.

# Seed of the env resets and the actor's noise (policy or gait), derived as make_dataset and gait_dataset derive
# them: a policy file with seed S rolls out the episodes of `make_dataset --seed S` (its first part), the gait
# those of `gait_dataset --seed S`. Defaults to 0 if unspecified.
seed: 0

# Speed relative to real time; 0 = as fast as possible (then use publish_clock and /use_sim_time so the other
# nodes follow the sim's clock). Defaults to 1.0 if unspecified.
real_time_factor: 1.0

# Publish /clock with the sim time (k + 1) * dt of step k. Defaults to false if unspecified.
publish_clock: false

# Stop after this many control steps; 0 = run until shut down. Defaults to 0 if unspecified.
steps: 0

# Stop after this many episodes (at the end of the last one); 0 = no limit. With steps, the first limit reached
# stops the run. Defaults to 0 if unspecified.
episodes: 0

# Wall seconds to wait before the first step until joint_state_topic, outcome_topic and (with publish_clock) /clock
# have a subscriber, publishing the start time on /clock meanwhile, then half a second more: so that a recorder started
# with the sim (launch/record_sim.launch) gets every step. No subscriber in time is FATAL. 0 = start at once.
# Defaults to 0 if unspecified.
wait_for_subscribers: 0.0

# Wall seconds to stay up after the last step (steps or episodes reached), so that subscribers receive what is still
# in flight before the node exits (and, being required, ends its launch). Defaults to 0 if unspecified.
linger: 0.0

# Outgoing messages held per topic and subscriber; a subscriber further behind loses the oldest. 0 = unlimited:
# nothing is lost while a subscriber lags (rosbag record at real_time_factor 0), memory grows instead.
# Defaults to 10 if unspecified.
queue_size: 10

# sensor_msgs/JointState of every hinge and slide joint, the root's included (position, velocity, applied
# torque = gear * action, 0 if unactuated), published before the step's commands. Defaults to joint_states if
# unspecified.
joint_state_topic: joint_states

# One std_msgs/Float64 per actuated joint carrying the policy's normalised action in [-1, 1] (what a D4RL
# dataset's `actions` hold). Defaults to <joint>_effort_controller/command if unspecified.
command_topics: [sim/bthigh_effort_controller/command, sim/bshin_effort_controller/command,
                 sim/bfoot_effort_controller/command, sim/fthigh_effort_controller/command,
                 sim/fshin_effort_controller/command, sim/ffoot_effort_controller/command]

# corimp/StepOutcome per control step: the env's reward, terminated and truncated, stamped with the time of the
# state the step led to (which, at an episode end, is published as a tick of its own). What bag_to_hdf5 needs for
# a D4RL dataset's rewards, terminals and timeouts (config/converter_sim_<env>.yaml). Defaults to step_outcome if
# unspecified.
outcome_topic: sim/step_outcome
