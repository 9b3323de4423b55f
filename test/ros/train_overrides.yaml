# config/train.yaml's keys that train_launch.test changes: a tiny imputer and a few hundred agent updates.
imputer_training:
  hidden: 64
  batch: 128
  lr: 0.003
  max_epochs: 60
  patience: 60
  joint_names: [thigh_joint, leg_joint, foot_joint]
  wait_for_data: 60  # the test writes the dataset once both jobs' progress publishers are connected

agent_training:
  steps: 300
  eval_every: 100
  eval_episodes: 2
  checkpoint_every: 100
  progress_period: 0.2
  td3bc_batch: 64
