# The smoke experiment: two cells on a tiny hopper dataset, a few hundred updates, for the tests and the demo
# (about 10 s on 2 cores). It runs every stage of a cell: make_dataset, corrupt, repair, train, score.
#   build/bin/run_experiment --config config/experiment_smoke.yaml --out runs/smoke
# Every key of this file is described in config/experiment_paper.yaml.

name: smoke
threads_per_job: 1

imputer:
  max_epochs: 3
  hidden: 64

agent:
  steps: 300
  eval_every: 100
  eval_episodes: 2
  checkpoint_every: 100

slurm:
  mem: 1G
  time: "00:10:00"
  poll_seconds: 1   # the tests wait on the queue

grids:
  - name: smoke
    envs: [hopper]
    qualities: [medium]
    dataset: {source: make_dataset, size: 3000, seed: 0}
    dims: [2]
    rates: [0.5]
    methods: [oracle, corimp]
    agents: [td3bc]
    seeds: [0]
