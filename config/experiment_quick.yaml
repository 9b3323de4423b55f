# The quick experiment: what repairing dropped action channels is worth to TD3+BC, and how well each
# imputer repairs, at the scale one 2-core machine affords in under two hours.
#   build/bin/run_experiment --config config/experiment_quick.yaml --out runs/quick
#   scripts/experiment_report.py runs/quick --out runs/quick/report
# Measured on an AMD EPYC Zen 5 (AVX-512 kernel, 2 cores, 2 jobs of 1 thread): 81 min (9,127 s of step
# processes; docs/results/quick/README.md). An AVX2-only Zen 2 runs the RL updates ~1.7x slower
# (bench/RESULTS.md), about 2.2 h in all: there, agent.steps 40000 keeps it within two hours.
#
# What it answers (the paper's Fig. 8 and Fig. 7 questions):
#   fig8: TD3+BC on the three medium datasets (1M rows each) with 2 dims missing at rate 0.7, for every method
#         (oracle = complete data, zero, mean, mice = the paper's LR, knn, corimp, corimp_ctx = ours, discard).
#   fig7: the RMSE of every imputer over rates 0.1-0.9 (2 dims), on 100k-row datasets (RMSE only, no agent).
#   ros:  the design card as one row: hopper-medium recorded through ROS (sim_node -> rosbag record ->
#         bag_to_hdf5), corrupted, repaired and scored like the others; ros_twin is make_dataset's file of the
#         same policy, seed and rows, whose oracle score the ROS dataset's is compared with.
# Smaller than the paper in two places, both measured: TD3+BC runs 50k updates instead of 1M (the score is the
# mean of the evaluations at 30k-50k; by then behaviour cloning has shaped the policy, which is where
# zero-filled actions do their harm), and the learned imputers stop after at most 20 epochs (on 1M rows an epoch
# is 210k rows, ~12 s; the validation loss is within a few percent of its final value by then).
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

agent:
  steps: 50000
  eval_every: 5000
  eval_episodes: 10
  checkpoint_every: 25000

grids:
  - name: fig8
    envs: [halfcheetah, hopper, walker2d]
    qualities: [medium]
    dataset: {source: make_dataset, size: 1000000, seed: 0}
    dims: [2]
    rates: [0.7]
    patterns: [block]
    methods: [oracle, zero, mean, mice, knn, corimp, corimp_ctx, discard]
    agents: [td3bc]
    seeds: [0]

  - name: fig7
    envs: [halfcheetah, hopper, walker2d]
    qualities: [medium]
    dataset: {source: make_dataset, size: 100000, seed: 0}
    dims: [2]
    rates: [0.1, 0.3, 0.5, 0.7, 0.9]
    patterns: [block]
    methods: [zero, mean, mice, knn, corimp, corimp_ctx]
    agents: []
    seeds: [0]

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
    seeds: [0]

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
    seeds: [0]
