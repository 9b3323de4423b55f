# Hopper's collapse on the quick preset's file size (README.md beside this file): the converged preset's settings
# (TD3+BC, 300k updates, 2 dims at rate 0.7) on 200k rows of hopper-medium, oracle and KNN, one seed.
# Every key is described in config/experiment_paper.yaml.

name: hopper_small
threads_per_job: 1

imputer:
  max_epochs: 100
  patience: 35
  hidden: 1024
  knn_neighbors: 5
  mice_rounds: 10
  context: transition
  uncertainty: gaussian
  partial_rows: true

agent:
  steps: 300000
  eval_every: 5000       # 60 points of each learning curve (curve.csv in the training's folder)
  eval_episodes: 10
  checkpoint_every: 10000

grids:
  - name: medium
    envs: [hopper]
    qualities: [medium]
    dataset: {source: make_dataset, size: 200000, seed: 0}
    dims: [2]
    rates: [0.7]
    patterns: [block]
    methods: [oracle, knn]
    agents: [td3bc]
    seeds: [0]
