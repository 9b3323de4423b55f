// The C++ side of run_imputer_bench.py: fits an imputer on `actions`/`mask` of an HDF5 file and
// imputes the same rows (scikit-learn's fit_transform), timing each phase. Prints one JSON line with
// the times and the process's peak resident memory; writes `imputed` for the equality check.
#include <CLI/CLI.hpp>
#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bench_util.h"
#include "corimp/data/error.h"
#include "corimp/impute/imputer_factory.h"

namespace {

// VmHWM of this process image; getrusage's ru_maxrss would include the forking parent's peak.
double peakResidentMiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  }
  return -1.0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Time one corimp imputer on an HDF5 file of actions and mask"};
  std::string method, input, output;
  app.add_option("--method", method, "imputer method (mice, knn, ...)")->required();
  app.add_option("--input", input, "HDF5 file with `actions` (N x A) and `mask` (N x A, 1 = observed)")->required();
  app.add_option("--output", output, "HDF5 file to write `imputed` to (empty = do not write)");
  CLI11_PARSE(app, argc, argv);
  try {
    const corimp::ModelState data = corimp::readModelFile(input);
    const corimp::MatrixF& actions = data.array("actions");
    const corimp::ActionMask mask = data.array("mask").cast<std::uint8_t>();
    const double input_mib = peakResidentMiB();

    std::unique_ptr<corimp::Imputer> imputer = corimp::makeImputer(method);
    const auto fit_start = std::chrono::steady_clock::now();
    imputer->fit(actions, mask, corimp::MatrixF());
    const double fit_seconds = corimp::bench::secondsSince(fit_start);
    const auto impute_start = std::chrono::steady_clock::now();
    const corimp::MatrixF imputed = imputer->impute(actions, mask, corimp::MatrixF());
    const double impute_seconds = corimp::bench::secondsSince(impute_start);

    const nlohmann::json report = {{"method", method},
                                   {"rows", actions.rows()},
                                   {"fit_s", fit_seconds},
                                   {"impute_s", impute_seconds},
                                   {"total_s", fit_seconds + impute_seconds},
                                   {"peak_rss_mib", peakResidentMiB()},
                                   {"rss_after_load_mib", input_mib}};
    std::cout << report.dump() << std::endl;
    if (!output.empty()) {
      corimp::ModelState result;
      result.arrays["imputed"] = imputed;
      corimp::writeModelFile(output, result);
    }
  } catch (const corimp::Error& e) {
    std::cerr << "bench_imputers: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
