# The converged experiment (issue 27): what repair is worth to an agent trained long enough that its score is
# what it learned, not how fast. TD3+BC, 300k updates, on 1M-row files, 3 seeds, at the paper's headline setting
# (2 dims missing at rate 0.7), for the oracle, zero-fill, KNN, CORIMP (the paper's) and corimp_ctx (ours).
#   build/bin/run_experiment --config config/experiment_converged.yaml --out runs/converged-s0 --seeds 0
#   build/bin/run_experiment --config config/experiment_converged.yaml --out runs/converged-s1 --seeds 1   # ...
#   scripts/experiment_report.py runs/converged-s0 runs/converged-s1 runs/converged-s2 --out runs/converged-report
# 60 trainings of 300k updates: about 15 core-hours on Zen 5 cores (the quick preset's TD3+BC trainings of 15k
# updates took a median 43 CPU-seconds there, docs/results/quick-s11), 4-5x that on a Zen 2; one shard per seed
# (44 steps, 20 trainings) is ~5 core-hours. Meant to run one shard after another over days,
# at low priority (nice -n 19) beside other work; --resume continues an interrupted shard from its checkpoints.
# The oracle's target: 90% of CORL's 1M-update TD3+BC scores on the same-named D4RL datasets (halfcheetah-medium
# 48.1, hopper-medium 60.4, walker2d-medium 82.7, halfcheetah-medium-expert 90.8); ours are make_dataset's files of
# the committed policies, not D4RL's, so the comparison is of level, not of the same data.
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
