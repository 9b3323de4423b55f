# Offline training jobs (launch/train.launch). train.launch loads this file at its root, so each section is the
# private namespace of the node of that name: imputer_training (train_imputer_node) fits an imputer on a dataset with
# dropped actions and writes the model imputer_node loads plus the repaired dataset; agent_training
# (train_agent_node) trains an offline RL agent on a dataset exactly as train_agent does. The launch args (dataset,
# env, algo, method, out_dir, seed, steps, ...) set the keys they name and win over this file. A key that is not
# listed here, or a value of the wrong type, stops the node at start with one FATAL line.
#
# Both nodes publish corimp/TrainingProgress (step, losses, latest evaluation, ETA, done) and stop cleanly on
# Ctrl-C: the agent between two updates with a checkpoint that `resume: true` continues from, the imputer after
# the current epoch without writing anything.

imputer_training:
  # Dataset with dropped actions (D4RL layout with action_mask). Required; train.launch sets it from `dataset`.
  #data: /path/to/gappy.hdf5

  # How a file without action_mask marks missing actions: none (all observed), nan or zero.
  # Defaults to none if unspecified.
  missing_as: none

  # Imputation method: zero, mean, hold_last, interpolate (in time, per episode), mice, knn, corimp (the paper's
  # MLP), corimp_ctx (corimp's own: sees the mask and the context; serves any missing set) or corimp_seq (also its
  # neighbours in time). Defaults to corimp if unspecified.
  method: corimp

  # Where the fitted imputer is saved: the model_file imputer_node loads (written atomically). Required;
  # train.launch sets it to <out_dir>/<method>.h5.
  #model_file: /path/to/corimp.h5

  # Also write the dataset with its missing actions filled (mask kept, metadata imputed_by set); the agent trains
  # on it when train.launch runs both stages. "" = do not write. Defaults to "" if unspecified.
  repaired_file: ""

  # What corimp_ctx sees besides the actions: transition (s, s'), state (s) or none. Other methods ignore it. For
  # imputer_node, fit the model its context_mode feeds: state for context_mode causal (the latest state, repaired
  # at once), transition for context_mode delayed (the row waits one control period for s'). train.launch's
  # `context` arg sets it. Defaults to transition if unspecified.
  context: transition

  # Joint names in action-dim order, recorded in the model file so imputer_node checks its `joints` against
  # them. [] = not recorded; otherwise one name per action dim. Defaults to [] if unspecified.
  joint_names: []

  # Seed of every random choice (70/15/15 split, initialisation, shuffles). Defaults to 0 if unspecified.
  seed: 0

  # Action bounds learned imputers clamp filled values to, for every dim. .nan: the dataset's own (its metadata
  # action_low / action_high, e.g. a converter's effort limits, or [-1, 1] for our envs' datasets; none for a
  # robot log without them). Bounds the observed actions leave are an error. Defaults to .nan if unspecified.
  action_low: .nan
  action_high: .nan

  # KNN: neighbours k. MICE: rounds. Defaults to 5 and 10 if unspecified (scikit-learn's). A KNN donor that
  # shares no observed dim with the row never counts (scikit-learn >= 1.6; the 1.2 release averages such
  # donors in when fewer than k others exist, which only happens on entry or burst masks).
  knn_neighbors: 5
  mice_rounds: 10

  # corimp / corimp_ctx: epoch cap and early-stopping patience (epochs without a better validation loss).
  # Progress is published after every epoch. Defaults to 1000 and 35 if unspecified. Patience 35 is the
  # paper's; the cap of 1000 epochs is ours (the paper stops on patience only).
  max_epochs: 1000
  patience: 35

  # corimp: hidden layer width (two layers), Adam learning rate and minibatch rows. Defaults to 1024, 0.0001
  # and 1024 if unspecified (the paper's).
  hidden: 1024
  lr: 0.0001
  batch: 1024

  # corimp_ctx: hidden layer width, Adam learning rate and minibatch rows. Defaults to 256, 0.001 and 256 if
  # unspecified.
  context_hidden: 256
  context_lr: 0.001
  context_batch: 256
  # corimp_ctx: whether each filled entry gets a standard deviation (written to repaired_file as
  # action_std, published by imputer_node): none, gaussian (a variance head) or ensemble (ensemble_members
  # networks with variance heads). Defaults to none and 5 if unspecified.
  uncertainty: none
  ensemble_members: 5
  # corimp_ctx (uncertainty none or gaussian): mean networks from different seeds whose mean fills the entries
  # (with gaussian, the variance network learns that mean's errors). Defaults to 1 if unspecified.
  mean_networks: 1
  # corimp_ctx: train on the observed entries of every row, not only on the complete ones. Defaults to false.
  partial_rows: false
  # corimp_ctx with context transition: the network also sees s' - s, the change the action caused
  # (ignored for other contexts). Defaults to true.
  transition_deltas: true
  # corimp_seq: the neighbours in time it reads: both (offline), past (for imputer_node in context_mode causal:
  # the last observed value and the rows before) or next_step (the next step too). Defaults to both.
  time_view: both
  # corimp_seq: what maps its inputs to a filled entry: mlp (corimp_ctx's network; on simulated HalfCheetah,
  # 200k rows) or ridge (a linear map per action dim; on a real arm's small log, docs/results/real/held_out.md).
  # Defaults to mlp.
  sequence_model: mlp

  # gzip level of repaired_file, 0 = none. Defaults to 0 if unspecified.
  gzip: 0

  # Name in TrainingProgress.job. Defaults to the node's name if unspecified.
  #job_name: imputer

  # Topic of corimp/TrainingProgress (latched; relative to the node's namespace), shared by both jobs.
  # Defaults to training_progress if unspecified.
  progress_topic: training_progress

  # Seconds to wait for `data` to appear (written atomically by another node of the launch); 0 = it must exist
  # at start. Defaults to 0 if unspecified.
  wait_for_data: 0

  # While waiting: the node writing `data`; the wait ends with a FATAL line if it leaves the ROS graph (or has not
  # joined it within 15 s) without writing the file. "" = wait for the file only. Defaults to "" if unspecified.
  wait_for_node: ""

agent_training:
  # Algorithm: td3bc or iql (offline, from `data`) or sac (online in the env; `data` unused). Required;
  # train.launch sets it from `algo`.
  #algo: td3bc

  # Env the agent is evaluated (sac: trained) in: halfcheetah, hopper or walker2d; the dataset's observation and
  # action widths must match it. Required; train.launch sets it from `env`.
  #env: hopper

  # D4RL-format dataset to train on: raw, corrupted or repaired. Required for td3bc and iql; train.launch sets it
  # from `dataset`, or to the imputer's repaired_file when it runs both stages.
  #data: /path/to/repaired.hdf5

  # Run directory: curve.csv/curve.json (learning curve), checkpoint.h5, snapshots/actor_<step>.h5,
  # actor_best.h5, actor_final.h5 and (offline) summary.json, as train_agent writes them. Required;
  # train.launch sets it to <out_dir>/<algo>.
  #out_dir: /path/to/run

  # Updates (offline) or env steps (sac) to train for, in total. Defaults to 1000000 if unspecified.
  steps: 1000000

  # Seed of networks, noise and env resets. Defaults to 0 if unspecified.
  seed: 0

  # Steps between evaluations, and deterministic episodes per evaluation (D4RL-normalised score).
  # Defaults to 5000 and 10 if unspecified.
  eval_every: 5000
  eval_episodes: 10

  # Steps between checkpoints (a Ctrl-C writes one too). Defaults to 25000 if unspecified.
  checkpoint_every: 25000

  # Seconds between progress lines on stderr and progress messages (evaluations publish one each as well).
  # Defaults to 10.0 if unspecified.
  progress_period: 10.0

  # Continue from out_dir/checkpoint.h5 (and replay.h5) if present; the curve is kept up to the checkpoint.
  # IQL resumes only with the steps it started with (its actor's cosine learning-rate schedule spans them).
  # Defaults to false if unspecified.
  resume: false

  # How a file without action_mask marks missing actions: none, nan or zero. Defaults to none if unspecified.
  missing_as: none

  # The "discard" baseline: drop rows with any missing action. false = train on the stored actions (imputed ones
  # in a repaired file). Defaults to false if unspecified.
  drop_incomplete_actions: false

  # Train on (s - mean) / (std + 1e-3) (TD3+BC, CORL). Defaults to true if unspecified.
  normalize_states: true

  # TD3+BC hyper-parameters (the paper's for every D4RL locomotion dataset): alpha weighs the RL term against
  # behaviour cloning; policy_noise and noise_clip smooth the target policy; policy_freq critic updates per actor
  # update. Defaults to 2.5, 3e-4, 3e-4, 0.99, 0.005, 0.2, 0.5, 2 and 256 if unspecified.
  td3bc_alpha: 2.5
  td3bc_actor_lr: 0.0003
  td3bc_critic_lr: 0.0003
  td3bc_discount: 0.99
  td3bc_tau: 0.005
  td3bc_policy_noise: 0.2
  td3bc_noise_clip: 0.5
  td3bc_policy_freq: 2
  td3bc_batch: 256

  # IQL hyper-parameters (the paper's locomotion settings, CORL's iql.py): expectile of the V loss, inverse
  # temperature beta, learning rates (the actor's is cosine-decayed over `steps`), deterministic actor (CORL's
  # hopper-medium setting), reward scaling r * 1000 / (max - min episode return). Defaults to 0.7, 3.0, 3e-4,
  # 3e-4, 3e-4, 0.99, 0.005, false, true and 256 if unspecified.
  iql_expectile: 0.7
  iql_beta: 3.0
  iql_actor_lr: 0.0003
  iql_critic_lr: 0.0003
  iql_value_lr: 0.0003
  iql_discount: 0.99
  iql_tau: 0.005
  iql_deterministic: false
  iql_reward_scale: true
  iql_batch: 256

  # SAC hyper-parameters (rlkit's examples/sac.py): hidden widths of policy and Q networks, learning rates
  # (policy_lr also for alpha), discount, target rate, reward scale. Defaults to [256, 256], 3e-4, 3e-4, 0.99,
  # 0.005 and 1.0 if unspecified.
  sac_hidden: [256, 256]
  sac_policy_lr: 0.0003
  sac_qf_lr: 0.0003
  sac_discount: 0.99
  sac_tau: 0.005
  sac_reward_scale: 1.0

  # sac: uniform random steps before the first update, replay buffer capacity, and whether checkpoints also
  # write replay.h5 (needed to resume exactly). Defaults to 1000, 1000000 and true if unspecified.
  warmup: 1000
  replay_size: 1000000
  replay_checkpoint: true

  # Name in TrainingProgress.job. Defaults to the node's name if unspecified.
  #job_name: agent

  # Topic of corimp/TrainingProgress (latched). Defaults to training_progress if unspecified.
  progress_topic: training_progress

  # Seconds to wait for `data` to appear; train.launch sets it from `wait_for_data` when the imputer runs first
  # (the agent then trains on its repaired file). 0 = it must exist at start. Defaults to 0 if unspecified.
  wait_for_data: 0

  # While waiting: the node writing `data` (train.launch: imputer_training); the wait ends with a FATAL line if
  # it exits without writing the file. "" = wait for the file only. Defaults to "" if unspecified.
  wait_for_node: ""
