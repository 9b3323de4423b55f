# bag_to_hdf5 on the rosbags-rs fixtures of ../shared/data/ros2 (test_bag_sqlite3, test_bag_mcap: the same
# messages in both storages; test/check_ros2_bags.py). Two JointStates 9.4 s apart carry joint1..3 with
# non-zero efforts (the actions); std_msgs/Float64 is an extra observation. (Its std_msgs/Bool says true 1.9 s
# after each JointState: as episodes.end_topic it would end every episode before a row.) The header stamps are all equal, so the grid runs on record time, at
# 0.5 Hz with 10 s of staleness and gap: every JointState makes rows.
joints: [joint1, joint2, joint3]
rate: 0.5
interpolation: zoh
time_source: record
stale_after: 10.0
observations:
  joint_states_topic: /test/sensor_msgs/joint_state
  positions: true
  velocities: true
  extra_topics: [/test/std_msgs/float64]
actions:
  source: joint_state_effort
  joints: [joint1, joint2, joint3]
  joint_state_topic: /test/sensor_msgs/joint_state
episodes:
  gap: 20.0
