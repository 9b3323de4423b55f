# channel_dropper_node for launch/real_replay.launch: a Franka Panda's joint_states replayed from a bag
# (../shared/data/real/franka_panda_gpmpc_pih_*.bag), its measured torques dropped. Every key and its default is
# documented in config/dropper.yaml; the launch file's args override the missing spec.
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
input_type: joint_state
input_state_topic: /franka_state_controller/joint_states
output_state_topic: dropped/joint_states
truth_state_topic: truth/joint_states
# NaN in the effort field: the joint's position and velocity stay in the message, as a robot's state stream does
# while an effort channel fails (omit would take them out too; imputer_node then holds their last values).
drop_as: nan
pattern: block
dims: 0
dim_list: [1, 3]
rate: 0.3
mean_burst: 10.0
seed: 0
horizon: 1000000
