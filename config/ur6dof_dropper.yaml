# channel_dropper_node for launch/real_replay.launch: the 6-DoF arm's /joint_state replayed from
# ../shared/data/real/ur6dof_gpmpc_acc_twobag_r1.bag, its efforts dropped. The arm's driver names no joint, so the
# fields are read in the order of `joints` (joints_by_index, as config/converter_ur6dof.yaml reads them) and a
# dropped effort goes out as NaN in its place. Every key is documented in config/dropper.yaml.
joints: [joint0, joint1, joint2, joint3, joint4, joint5]
joints_by_index: true
input_type: joint_state
input_state_topic: /joint_state
output_state_topic: dropped/joint_states
truth_state_topic: truth/joint_states
drop_as: nan
pattern: block
dims: 0
dim_list: [0, 1]
rate: 0.5
mean_burst: 10.0
seed: 0
horizon: 1000000
