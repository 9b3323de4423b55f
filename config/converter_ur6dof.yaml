# bag_to_hdf5 config for the 6-DoF arm of gp_mpc's acceptance study (ur6dof_gpmpc_acc_twobag_r1.bag;
# ../shared/data/real/README.md): its /joint_state has 6 positions and 6 efforts but no names and no velocities.
# Every key is documented in config/converter.yaml.
#   bag_to_hdf5 ur6dof_gpmpc_acc_twobag_r1.bag -o ur6dof.hdf5 --config config/converter_ur6dof.yaml
# The effort units are not documented (they look like motor currents); the actions are the effort field as given.

# The arm's channels 0..5 in the order of the fields (the bag names none; joints_by_index reads them in order).
joints: [joint0, joint1, joint2, joint3, joint4, joint5]
joints_by_index: true

# The driver publishes about every 20.2 ms (49.5 Hz on average, steps of 19.9 to 20.8 ms), but its loop drifts
# by up to 14 ms against any fixed grid: at 49.5 Hz, mid-way (phase 0.5), 3 of the 1348 messages are held for
# two rows and 3 are skipped; at 50 Hz none would be skipped but 13 held twice.
rate: 49.5
phase: 0.5
interpolation: zoh
# header.stamp: the arm's clock, more regular than the recorder's (5 held twice and 5 skipped on record time) but
# 362 s ahead of it, so no sample is final before the bag ends and the whole bag is held in memory until then (about
# 0.3 MB here); for long bags of this arm, time_source: record streams instead.
time_source: header

stale_after: 0.03

observations:
  joint_states_topic: /joint_state
  positions: true
  # the bag has none
  velocities: false

actions:
  source: joint_state_effort
  joint_state_topic: /joint_state

rewards:
  source: none

episodes:
  # two periods without a message end the episode (the bag has no such gap)
  gap: 0.05
