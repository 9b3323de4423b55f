# experiment_node parameters (private namespace): run_experiment as a ROS node. launch/experiment.launch loads
# this file and sets the keys its args name, which win over it. A key that is not listed here, or a value of the
# wrong type, stops the node at start with one FATAL line.

# The experiment file (config/experiment_*.yaml: grids, imputer, agent and Slurm settings). Required; the launch
# sets it from `config`.
#config: /path/to/experiment_quick.yaml

# The run folder: plan.json, cache/ (datasets, corruptions, repairs), runs/ (agents), steps/, results.csv.
# Required; the launch sets it from `out_dir`.
#out_dir: /data/runs/quick

# local (this machine) or slurm (every ready step a task of an sbatch --array job; out_dir on a filesystem the
# cluster's nodes see). Defaults to local if unspecified.
backend: local

# local: steps run at once; 0 = one per core (each with one GEMM thread, measured fastest). Defaults to 0.
jobs: 0

# local: true runs the steps at nice 19, each in a session of its own whose autogroup is at nice 19 too, so a long
# grid can run beside the robot's own nodes (roslaunch gives each node a session, and nice alone counts only
# within one). Defaults to false.
background: false

# Continue the run in out_dir: finished steps are kept, failed ones retried, trainings resumed from their
# checkpoints. Without it a folder that holds a run is refused. Defaults to false if unspecified.
resume: false

# Run only these of the grids' seeds, e.g. [3, 4]: a shard of the experiment, as run_experiment --seeds gives
# (scripts/experiment_report.py merges the shards' folders). A seed that is in no grid stops the node at start.
# Defaults to [] (every seed) if unspecified.
seeds: []

# Where run_experiment and the tools are (each step runs as a run_experiment process). Defaults to the build's
# bin folder if unspecified.
#bin_dir: /path/to/build/bin

# corimp/ExperimentProgress topic (latched) and the seconds between two messages while steps run (one is also
# sent whenever a step ends). Default to experiment_progress and 10 if unspecified.
progress_topic: experiment_progress
progress_period: 10.0
