#include "corimp/experiment/slurm_backend.h"

#include "corimp/data/error.h"

namespace corimp::experiment {

SlurmBackend::SlurmBackend(std::string runner, SlurmSettings settings, int threads_per_job)
    : runner_(std::move(runner)), settings_(std::move(settings)), threads_per_job_(threads_per_job) {}

void SlurmBackend::run(const Plan&, const std::vector<std::string>&, RunMonitor&) {
  throw Error("--backend slurm: not available in this build yet");
}

}  // namespace corimp::experiment
