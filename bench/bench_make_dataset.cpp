// Time to roll a 256x256 tanh-Gaussian policy out into a 1M-row halfcheetah dataset (make_dataset's
// collection and HDF5 writing, one thread), split into env stepping, policy and the rest.
#include <CLI/CLI.hpp>
#include <cblas.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "corimp/rl/tanh_gaussian_actor.h"
#include "corimp/sim/collect_dataset.h"
#include "corimp/sim/make_env.h"

int main(int argc, char** argv) {
  CLI::App app{"Time a make_dataset-style collection", "bench_make_dataset"};
  std::int64_t rows = 1000000;
  std::string env = "halfcheetah";
  app.add_option("--rows", rows, "rows to collect")->capture_default_str();
  app.add_option("--env", env, "task")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    openblas_set_num_threads(1);
    const auto environment = corimp::makeEnv(env);
    corimp::TanhGaussianActor policy(environment->observationDim(), environment->actionDim(), {256, 256}, 0);
    const std::string path = (std::filesystem::temp_directory_path() / "corimp_bench_dataset.hdf5").string();
    corimp::DatasetWriter writer(path, environment->observationDim(), environment->actionDim(), {},
                                 environment->model().nq, environment->model().nv);
    corimp::RolloutOptions options;
    options.rows = rows;
    const auto start = std::chrono::steady_clock::now();
    corimp::collectRollouts(*environment, &policy, options, writer);
    writer.finish({{"env", env}});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %ld rows (256x256 policy, sampled actions) in %.1f s = %.0f rows/s, %.1f MB\n", env.c_str(),
                long(rows), seconds, rows / seconds, std::filesystem::file_size(path) / 1e6);
    std::filesystem::remove(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_make_dataset: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
