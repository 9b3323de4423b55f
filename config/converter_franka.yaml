# bag_to_hdf5 config for the Franka Emika Panda bags of gp_mpc (franka_panda_gpmpc_pih_*.bag: peg-in-hole under
# a Cartesian impedance controller; ../shared/data/real/README.md). Every key is documented in config/converter.yaml.
#   bag_to_hdf5 franka_panda_gpmpc_pih_*.bag -o franka.hdf5 --config config/converter_franka.yaml
# Observations: positions and velocities of the 7 arm joints; actions: the measured joint torques (tau_J, Nm) of
# the same messages. Each bag is a recording of its own: an episode (or more, see episodes.gap) on its own grid.

joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]

# One row per message. franka_state_controller publishes every 0.034 s (29.41 Hz): its header stamps stay within
# 0.4 ms of t0 + k * 0.034 s over a whole bag. A grid on the messages themselves (phase 0) would hold a message
# twice whenever the next one is stamped a little after its grid point, and skip one later (65 of back_2's 242);
# phase 0.5 samples mid-way between two messages, 17 ms from either, so each sample takes exactly the message
# before it. linear would blend two messages into every row instead.
rate: 29.41176470588235
phase: 0.5
interpolation: zoh
# The robot's stamps: they are regular, the recorder's times wander by up to 0.9 ms more.
time_source: header
# The stamps lag the record times by 0.1 to 1.5 ms.
max_delay: 0.02

# A sample is 17 ms after its message; one lost message makes it 51 ms.
stale_after: 0.04

observations:
  joint_states_topic: /franka_state_controller/joint_states
  positions: true
  velocities: true

actions:
  # The effort field: the measured torque tau_J, in Nm (joint_states_desired holds the commanded tau_J_d).
  source: joint_state_effort
  joint_state_topic: /franka_state_controller/joint_states
  # Franka's documented joint torque limits (Nm): the metadata's action_low / action_high.
  effort_limits: [87, 87, 87, 87, 12, 12, 12]

# No reward is recorded on these bags: every reward is 0 (repair and dataset_info need none).
rewards:
  source: none

episodes:
  # A lost message ends the episode (pih_3 loses one, 4.2 s in): the row across it would span two periods, and
  # the row before it hold the same state twice. It costs the two rows around it, which is why pih_3 has 283
  # rows from 286 messages where the other bags have 2 fewer rows than messages (the last message is only a
  # next state: the grid point after it is past the data).
  gap: 0.04
