// CORIMP training rows/s (4 -> 1024 -> 1024 -> 2, batch 1024, Huber, Adam: CorimpImputer::fit itself)
// next to PyTorch CPU doing the same steps in the same run (bench/peer_corimp_torch.py, torch 1 thread,
// OpenBLAS 2 threads: its best setting here), and the achieved GFLOP/s next to the 1024x1024x1024 GEMM
// rates (ours and OpenBLAS's) measured in this run.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "bench_util.h"
#include "corimp/impute/corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"

namespace {

// 6 action dims: 0..3 never missing (the inputs), 4 and 5 missing together in every 10th row.
void makeActions(Eigen::Index rows, corimp::MatrixF& actions, corimp::ActionMask& mask) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  actions.resize(rows, 6);
  mask = corimp::ActionMask::Ones(rows, 6);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (int j = 0; j < 4; ++j) actions(i, j) = uniform(rng);
    actions(i, 4) = std::sin(3.0f * actions(i, 0)) * actions(i, 2);
    actions(i, 5) = std::sin(3.0f * actions(i, 1)) * actions(i, 3);
    if (i % 10 == 0) mask.row(i).tail(2).setZero();
  }
}

nlohmann::json runPeer(const std::string& script, Eigen::Index rows, int epochs) {
  return corimp::bench::runPeer("OPENBLAS_NUM_THREADS=2 /usr/bin/python3 " + script + " --rows " +
                                std::to_string(rows) + " --epochs " + std::to_string(epochs) + " --torch-threads 1");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"CORIMP training throughput against PyTorch CPU"};
  int trainRows = 16384;
  int epochs = 2;
  bool skipPeer = false;
  std::string jsonPath;
  app.add_option("--rows", trainRows, "training rows per epoch (70% of the complete rows)");
  app.add_option("--epochs", epochs, "epochs timed on each side");
  app.add_flag("--no-peer", skipPeer, "skip the PyTorch run");
  app.add_option("--json", jsonPath, "also write the results as JSON here");
  CLI11_PARSE(app, argc, argv);
  corimp::bench::printMachine();
  try {
    const corimp::bench::GemmRates gemm = corimp::bench::measureGemm(1024, 10);

    // complete rows are 90%; 70% of them train
    const auto rows = static_cast<Eigen::Index>(std::ceil(trainRows / 0.7 / 0.9));
    corimp::MatrixF actions;
    corimp::ActionMask mask;
    makeActions(rows, actions, mask);
    corimp::ImputerSettings options;
    options.max_epochs = epochs;
    corimp::CorimpImputer imputer(corimp::corimpConfig(options));
    imputer.fit(actions, mask, corimp::MatrixF());
    const corimp::CorimpTrainingReport& report = imputer.trainingReport();
    const int hidden = options.hidden;
    // forward 2 flops per multiply-add, backward twice that (dInput is skipped for the first layer only)
    const double flopsPerRow = 6.0 * (4.0 * hidden + double(hidden) * hidden + hidden * 2.0);
    const double ourGflops = report.rows_per_second * flopsPerRow / 1e9;

    const char* coretype = std::getenv("OPENBLAS_CORETYPE");
    std::printf(
        "GEMM 1024^3, this process's threads: ours %.1f GFLOP/s, OpenBLAS %.1f GFLOP/s (OPENBLAS_CORETYPE=%s)\n",
        gemm.ours, gemm.openblas, coretype != nullptr ? coretype : "unset");
    std::printf(
        "corimp  4->%d->%d->2 batch %d: %d train rows x %d epochs: %.0f rows/s, %.1f GFLOP/s (%.0f%% of our GEMM)\n",
        hidden, hidden, options.batch, static_cast<int>(report.train_rows), report.epochs, report.rows_per_second,
        ourGflops, 100.0 * ourGflops / gemm.ours);
    nlohmann::json result = {{"gemm_gflops", gemm.ours},
                             {"openblas_gemm_gflops", gemm.openblas},
                             {"train_rows", report.train_rows},
                             {"epochs", report.epochs},
                             {"corimp_rows_per_second", report.rows_per_second},
                             {"corimp_gflops", ourGflops}};
    if (!skipPeer) {
      const nlohmann::json peer = runPeer(CORIMP_BENCH_DIR "/peer_corimp_torch.py", report.train_rows, epochs);
      const double peerRate = peer.at("rows_per_second").get<double>();
      std::printf("pytorch %s (1 thread, OpenBLAS 2 threads): %.0f rows/s, %.1f GFLOP/s (%.0f%% of OpenBLAS GEMM)\n",
                  peer.at("torch").get<std::string>().c_str(), peerRate, peerRate * flopsPerRow / 1e9,
                  100.0 * peerRate * flopsPerRow / 1e9 / gemm.openblas);
      std::printf("ratio corimp / pytorch: %.2fx\n", report.rows_per_second / peerRate);
      result["pytorch_rows_per_second"] = peerRate;
      result["ratio"] = report.rows_per_second / peerRate;
    }
    if (!jsonPath.empty()) std::ofstream(jsonPath) << result.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_corimp_train: %s\n", e.what());
    return 1;
  }
  return 0;
}
