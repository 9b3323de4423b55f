# The hopper question (issue 27): the paper's hopper-medium collapses to ~10 with every imputer at rate 0.7; at 15k
# updates ours kept 78-87% of the oracle, and at 300k (converged seed 0) zero, KNN and CORIMP fell to a third of it.
# Is it the dims, the rate, or the length of training? Every 2-dim subset of hopper's 3 action dims, rates 0.1 and
# 0.7, zero / KNN / CORIMP and the oracle, TD3+BC for 300k updates on the 1M-row file, 3 seeds.
#   build/bin/run_experiment --config config/experiment_hopper.yaml --out runs/hopper-s0 --seeds 0   # one shard
#   scripts/experiment_report.py runs/hopper-s0 runs/hopper-s1 runs/hopper-s2 --out runs/hopper-report
# Per seed: 19 trainings (the oracle once), about 5 core-hours on Zen 5 cores (the converged preset's trainings took
# 0.23 CPU-hours each there). The settings are the converged preset's, so its hopper cells at dims (0, 1), rate 0.7
# are these cells too. Every key is described in config/experiment_paper.yaml.

name: hopper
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
  eval_every: 5000
  eval_episodes: 10
  checkpoint_every: 10000

grids:
  - name: hopper_dims
    envs: [hopper]
    qualities: [medium]
    dataset: {source: make_dataset, size: 1000000, seed: 0}
    dims: [[0, 1], [0, 2], [1, 2]]
    rates: [0.1, 0.7]
    patterns: [block]
    methods: [oracle, zero, knn, corimp]
    agents: [td3bc]
    seeds: [0, 1, 2]
