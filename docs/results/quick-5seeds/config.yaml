# The quick experiment: what repairing dropped action channels is worth to TD3+BC and IQL, and how well
# each imputer repairs, at the scale a 2-core machine of either CPU kind affords in under two hours per seed.
# Five seeds, run as one shard per seed (one folder each; the report merges them):
#   build/bin/run_experiment --config config/experiment_quick.yaml --out runs/quick-s0 --seeds 0
#   build/bin/run_experiment --config config/experiment_quick.yaml --out runs/quick-s1 --seeds 1   # ... to 4
#   scripts/experiment_report.py runs/quick-s0 runs/quick-s1 ... --out runs/quick-report
# The times below are of one seed.
# Measured on an AMD EPYC Zen 5 (AVX-512 kernel, 2 cores, 2 jobs of 1 thread): 43 min while other builds shared
# the cores; its steps used 3,450 CPU-seconds, ~29 min on two idle cores. Estimated for an AVX2-only Zen 2 from
# the benches (RL updates ~4-5x slower there, CORIMP fits ~2.5x): ~1 h 50 min. docs/results/quick/README.md.
#
# What it answers (the paper's Fig. 8, Tables 1-2 at one setting, and Fig. 7):
#   fig8:   TD3+BC on the three medium datasets with 2 dims missing at rate 0.7, for every method
#           (oracle = complete data, zero, mean, mice = the paper's LR, knn, corimp, corimp_ctx = ours, discard).
#   iql:    IQL on the same repaired files, for oracle, zero, corimp and corimp_ctx (the paper's Table 2 question:
#           does the repair pay with the other agent too?).
#   fig7:   the RMSE of every imputer over rates 0.1-0.9 (2 dims), on 50k-row datasets (RMSE only, no agent).
#   ros:    the design card as one row: hopper-medium recorded through ROS (sim_node -> rosbag record ->
#           bag_to_hdf5), corrupted, repaired and scored like the others; ros_twin is make_dataset's file of the
#           same policy, seed and rows, whose oracle score the ROS dataset's is compared with.
# Smaller than the paper in three places, all chosen from measurements:
#   - 15k updates instead of 1M (score = mean of the last five evaluations, 9k-15k). In 50k-update runs of every
#     method (docs/results/quick/README.md), the methods already fall into their final groups by 20k:
#     oracle ~ corimp_ctx ~ discard > LR / KNN / CORIMP > Mean > Zero on halfcheetah and walker2d. A Zen 2 core
#     runs the updates ~4x slower than a Zen 5 core (bench/RESULTS.md with the issue's Zen 2 PyTorch rates), which
#     is what sets the update count: 39 trainings of 15k fit in two hours there, of 50k they would not.
#   - 200k rows per medium dataset for the agents (D4RL's have 1M); 15k updates of 256 samples see 19 passes of it.
#   - the learned imputers stop after at most 20 epochs (the validation loss is within a few percent of its final
#     value by then).
# Every key of this file is described in config/experiment_paper.yaml.

name: quick
threads_per_job: 1

imputer:
  max_epochs: 20
  patience: 35
  hidden: 1024
  knn_neighbors: 5
  mice_rounds: 10
  context: transition
  uncertainty: gaussian   # corimp_ctx (ours) with sigma and partial rows; CORIMP stays the paper's
  partial_rows: true

agent:
  steps: 15000
  eval_every: 1500
  eval_episodes: 10
  checkpoint_every: 5000

grids:
  - name: fig8
    envs: [halfcheetah, hopper, walker2d]
    qualities: [medium]
    dataset: {source: make_dataset, size: 200000, seed: 0}
    dims: [2]
    rates: [0.7]
    patterns: [block]
    methods: [oracle, zero, mean, hold_last, interpolate, mice, knn, corimp, corimp_ctx, discard]
    agents: [td3bc]
    seeds: [0, 1, 2, 3, 4]

  - name: iql
    envs: [halfcheetah, hopper, walker2d]
    qualities: [medium]
    dataset: {source: make_dataset, size: 200000, seed: 0}
    dims: [2]
    rates: [0.7]
    patterns: [block]
    methods: [oracle, zero, corimp, corimp_ctx]
    agents: [iql]
    seeds: [0, 1, 2, 3, 4]

  - name: fig7
    envs: [halfcheetah, hopper, walker2d]
    qualities: [medium]
    dataset: {source: make_dataset, size: 50000, seed: 0}
    dims: [2]
    rates: [0.1, 0.3, 0.5, 0.7, 0.9]
    patterns: [block]
    methods: [zero, mean, hold_last, interpolate, mice, knn, corimp, corimp_ctx]
    agents: []
    seeds: [0, 1, 2, 3, 4]

  - name: ros
    envs: [hopper]
    qualities: [medium]
    # 100 episodes at twice real time: ~53k rows in ~4 min (faster than that, rosbag record drops messages)
    dataset: {source: ros, episodes: 100, seed: 0, real_time_factor: 2}
    dims: [2]
    rates: [0.7]
    patterns: [block]
    methods: [oracle, corimp_ctx]
    agents: [td3bc]
    seeds: [0, 1, 2, 3, 4]

  - name: ros_twin
    envs: [hopper]
    qualities: [medium]
    # make_dataset's first 100 hopper-medium episodes at seed 0 end at row 53,024: the rows the ROS recording holds
    dataset: {source: make_dataset, size: 53024, seed: 0}
    dims: [2]
    rates: [0.7]
    patterns: [block]
    methods: [oracle]
    agents: [td3bc]
    seeds: [0, 1, 2, 3, 4]
