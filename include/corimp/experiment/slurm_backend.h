#pragma once
// Runs steps as tasks of `sbatch --array` jobs on a Slurm cluster whose filesystem holds the run folder.
// It uses nothing but sbatch, squeue and scancel, and learns each task's outcome from the status file the
// step process writes (accounting, hence sacct, is often off).

#include "corimp/experiment/backend.h"

namespace corimp::experiment {

class SlurmBackend : public Backend {
 public:
  SlurmBackend(std::string runner, SlurmSettings settings, int threads_per_job);
  std::string name() const override { return "slurm"; }
  void run(const Plan& plan, const std::vector<std::string>& pending, RunMonitor& monitor) override;

 private:
  std::string runner_;
  SlurmSettings settings_;
  int threads_per_job_;
};

}  // namespace corimp::experiment
