#pragma once
// Runs steps on this machine, `jobs` at a time, as soon as their dependencies are done.

#include "corimp/experiment/backend.h"

namespace corimp::experiment {

class LocalBackend : public Backend {
 public:
  /// `runner`: the run_experiment executable; each step process gets OMP_NUM_THREADS=threads_per_job and,
  /// with `background`, runs at nice 19 in a session of its own (SpawnOptions::background).
  LocalBackend(std::string runner, int jobs, int threads_per_job, bool background = false);
  std::string name() const override { return "local"; }
  void run(const Plan& plan, const std::vector<std::string>& pending, RunMonitor& monitor) override;

 private:
  std::string runner_;
  int jobs_;
  int threadsPerJob_;
  bool background_;
};

}  // namespace corimp::experiment
