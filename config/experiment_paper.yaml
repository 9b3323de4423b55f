# The paper's full protocol (CORIMP, Tables 1-4 and Figs. 2, 6-8), plus ours (corimp_ctx) and the discard
# baseline: 2,352 cells, 2,088 trainings of 1M updates (the oracle serves every rate), roughly 2,000 core-hours
# at ~300 updates/s per core plus evaluations, so it is
# meant for a Slurm cluster:
#   build/bin/run_experiment --config config/experiment_paper.yaml --out /shared/corimp-paper --backend slurm
#   scripts/experiment_report.py /shared/corimp-paper --out /shared/corimp-paper/report
# --out must be on a filesystem every node sees; the tools run from the build that run_experiment is in.
# Re-run with --resume to pick up after an interruption: finished steps are kept, failed ones retried,
# interrupted trainings continue from their checkpoints.
#
# This file documents every key; the other experiment_*.yaml files use the same keys.

# Names the run in results.json and the report. Required.
name: paper

# GEMM threads of every step process (OMP_NUM_THREADS). One thread per job, one job per core was measured
# fastest for our network sizes (bench/RESULTS.md). Defaults to 1 if unspecified.
threads_per_job: 1

# impute_dataset's settings for every repair (the paper's CORIMP and our defaults). Every option of impute_dataset
# can be set here under its param name (config/train.yaml lists them: lr, batch, context_hidden, context_lr,
# context_batch, ensemble_members, mean_networks, transition_deltas, time_view, action_low, action_high, ...);
# the plan passes every one to each repair, spelt as the tool takes it (one table: forEachImputerOption).
imputer:
  max_epochs: 1000     # CORIMP / corimp_ctx epoch cap besides early stopping (ours). Defaults to 1000.
  patience: 35         # early-stopping patience in epochs (the paper's). Defaults to 35.
  hidden: 1024         # hidden width of the two layers (the paper's). Defaults to 1024.
  knn_neighbors: 5     # KNN's k (scikit-learn's default, the paper's). Defaults to 5.
  mice_rounds: 10      # MICE's rounds (scikit-learn's max_iter, the paper's). Defaults to 10.
  context: transition  # what corimp_ctx sees besides the actions: transition, state or none. Defaults to transition.
  uncertainty: gaussian  # corimp_ctx's sigma per filled entry (action_std): none, gaussian or ensemble. Defaults to gaussian.
  partial_rows: true   # corimp_ctx also trains on the observed entries of incomplete rows. Defaults to true.

# train_agent's settings for every agent. Every setting TD3+BC or IQL reads can be set here under its param name
# (config/train.yaml's agent_training section describes each; one table, forEachAgentTrainingOption, for the
# tool's flags, the node's params and this). A train command names the loop's settings and any other that differs
# from train_agent's default, and only to the algorithm that reads it: changing iql_beta retrains only the IQL
# cells of a resumed run. The plan sets algo, env, seed, data, out_dir, resume (on), drop_incomplete_actions (the
# discard method) and missing_as for each cell; SAC's settings and warmup, replay_size, replay_checkpoint (online
# training only) mean nothing here and are refused.
agent:
  steps: 1000000         # updates. Defaults to 1000000.
  eval_every: 5000       # updates between evaluations. Defaults to 5000.
  eval_episodes: 10      # deterministic episodes per evaluation. Defaults to 10.
  checkpoint_every: 25000  # updates between checkpoints (what an interrupted task resumes from). Defaults to 25000.
  # Train on (s - mean) / (std + 1e-3), as TD3+BC and CORL's IQL do. Defaults to true.
  #normalize_states: true
  # TD3+BC (the paper's for every D4RL locomotion dataset). Defaults to the values shown.
  #td3bc_alpha: 2.5
  #td3bc_actor_lr: 0.0003
  #td3bc_critic_lr: 0.0003
  #td3bc_discount: 0.99
  #td3bc_tau: 0.005
  #td3bc_policy_noise: 0.2
  #td3bc_noise_clip: 0.5
  #td3bc_policy_freq: 2
  #td3bc_batch: 256
  # IQL (the paper's locomotion settings, CORL's iql.py). Defaults to the values shown.
  #iql_expectile: 0.7
  #iql_beta: 3.0
  #iql_actor_lr: 0.0003
  #iql_critic_lr: 0.0003
  #iql_value_lr: 0.0003
  #iql_discount: 0.99
  #iql_tau: 0.005
  #iql_deterministic: false
  #iql_reward_scale: true
  #iql_batch: 256

# --backend slurm only: every pending step becomes a task of an `sbatch --array` job (datasets, then
# corruptions, then repairs, then trainings, each stage one array once the one before is done).
slurm:
  partition: ""        # sbatch --partition; "" = the cluster's default. Defaults to "".
  cpus_per_task: 1     # sbatch --cpus-per-task. Defaults to 1.
  mem: 8G              # sbatch --mem (a 2M-row medium-expert repair needs ~4 GB). Defaults to 4G.
  time: "06:00:00"     # sbatch --time per task (1M updates take ~1 h on one core). Defaults to 24:00:00.
  max_parallel: 0      # at most this many tasks at once (--array=...%N); 0 = no limit. Defaults to 0.
  retries: 2           # times a failed task is resubmitted before its cell is reported failed. Defaults to 2.
  poll_seconds: 30     # seconds between two squeue polls. Defaults to 10.
  extra_args: []       # passed to sbatch unchanged, e.g. [--account=mylab, --qos=long]. Defaults to [].

# The grids: every combination of a grid's lists is a cell (one results row). A cell that two grids share is
# run once. Keys of a grid:
#   name       names the grid in results.csv. Defaults to grid<N>.
#   envs       halfcheetah, hopper, walker2d.
#   qualities  random, medium, expert, medium-expert (D4RL's levels, from the policies in policies/).
#   dataset    source: make_dataset (MuJoCo rollouts; size rows per policy, so medium-expert has 2 x size) or
#              ros (sim_node recorded with rosbag, converted by bag_to_hdf5; episodes of at most 1000 steps);
#              seed of the rollouts (fixed across cell seeds, as D4RL's files are). Defaults to make_dataset,
#              1000000 rows, seed 0.
#   dims       missing dims per cell: a count, a list of dims ([[0, 3]]: an entry that is a list; [1, 2] means
#              the counts 1 and 2), or "1..C-1" (every count from 1 to the env's action dims - 1). A count's dims
#              are drawn once per env from dims_seed and are the same for every seed (the paper's protocol: "selected
#              once and fixed"; envs with as many action dims drop the same ones, and the c dims of a count are the
#              first c of the next count's draw); the cell ids and results name the dims themselves.
#   dims_seed  the seed a count's dims are drawn from (corrupt_dataset --dims C --seed dims_seed would drop the same
#              dims). Defaults to 0.
#   dims_per_seed  true: each cell's seed draws its own dims instead (the choice of dims then adds to the spread over
#              seeds). Defaults to false.
#   rates      missing rates p in [0, 1]: a chosen dim of a row is missing with probability p.
#   patterns   block (the paper's: a row loses all its chosen dims), entry or burst. Defaults to [block].
#   mean_burst burst pattern: mean drop-out length in rows. Defaults to 10.
#   methods    oracle (the complete data), zero, mean, hold_last, interpolate (in time, within episodes), mice
#              (the paper's LR), knn, corimp (the paper's), corimp_seq (ours: interpolation plus a learned correction),
#              corimp_ctx (ours), discard (rows with a missing action dropped).
#   agents     td3bc, iql; [] = RMSE-only cells (no training; oracle and discard then mean nothing).
#   seeds      seeds of the mask, the imputer and the agent (and of the dims with dims_per_seed). Defaults to [0].
#              run_experiment --seeds 3,4 runs only those of them (a shard: experiment_report.py merges the folders).
grids:
  # Tables 1 (TD3+BC) and 2 (IQL), Figs. 2, 6 and 8: 2 dims over the missing rates.
  - name: rates
    envs: [halfcheetah, hopper, walker2d]
    qualities: [medium, medium-expert]
    dims: [2]
    rates: [0.1, 0.3, 0.5, 0.7, 0.9]
    methods: [oracle, zero, mean, mice, knn, corimp, corimp_ctx, discard]
    agents: [td3bc, iql]
    seeds: [0, 1, 2]

  # Tables 3 and 4, Fig. 6: rate 0.5 over every number of missing dims.
  - name: dims
    envs: [halfcheetah, hopper, walker2d]
    qualities: [medium, medium-expert]
    dims: ["1..C-1"]
    rates: [0.5]
    methods: [oracle, zero, mean, mice, knn, corimp, corimp_ctx, discard]
    agents: [td3bc, iql]
    seeds: [0, 1, 2]

  # Fig. 2: TD3+BC on halfcheetah-medium with 3 dims over the rates (2 dims: the rates grid; rate 0.5 at 3 dims
  # is the dims grid's).
  - name: fig2
    envs: [halfcheetah]
    qualities: [medium]
    dims: [3]
    rates: [0.1, 0.3, 0.5, 0.7, 0.9]
    methods: [oracle, zero, corimp, corimp_ctx]
    agents: [td3bc]
    seeds: [0, 1, 2]
