#pragma once
// Runs steps as tasks of `sbatch --array` jobs on a Slurm cluster whose filesystem holds the run folder.
// It uses nothing but sbatch, squeue and scancel, and learns each task's outcome from the status file the
// step process writes (accounting, hence sacct, is often off: it is only asked why a task vanished).
//
// Every step whose dependencies are done is submitted at once, one array per batch of ready steps:
// DIR/slurm/array-N.steps lists the step ids, array-N.sh makes task i `exec runner --out DIR --run-step`
// the i-th of them, and its stdout/stderr go to array-N_<i>.out. Every poll_seconds, squeue tells which
// tasks are still queued; one that left the queue is done or failed by its status.json (a task with none,
// on two polls in a row, failed: cancelled, out of time or memory, or its node died) and is submitted
// again up to `retries` times. With max_parallel > 0 no more than that many tasks of the run are queued
// at once. A request the cluster can never run (pending as PartitionConfig, BadConstraints, ...) and a
// failing sbatch are Errors, after the run's jobs are cancelled. A stop cancels the tasks not started and
// sends SIGINT to the running step processes (they pass it on: a training writes its checkpoint and the
// step stays pending); whatever still runs 120 s later is scancelled.

#include "corimp/experiment/backend.h"

namespace corimp::experiment {

class SlurmBackend : public Backend {
 public:
  /// `runner`: the run_experiment executable, on a path the cluster's nodes see; each step process gets
  /// OMP_NUM_THREADS=threads_per_job. sbatch, squeue and scancel come from PATH (and SLURM_CONF, if set).
  SlurmBackend(std::string runner, SlurmSettings settings, int threads_per_job);
  std::string name() const override { return "slurm"; }
  void run(const Plan& plan, const std::vector<std::string>& pending, RunMonitor& monitor) override;

 private:
  std::string runner_;
  SlurmSettings settings_;
  int threadsPerJob_;
};

}  // namespace corimp::experiment
