// Distance-correlation matrix: the O(n log n) algorithm against numpy's O(n^2) definition at a size
// numpy can do (same run, ratio printed), then the full 1M x 6 matrix in seconds.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "bench_util.h"
#include "corimp/metrics/distance_correlation.h"

namespace {

corimp::MatrixF correlatedActions(Eigen::Index n) {
  std::mt19937 rng(0);
  std::normal_distribution<float> normal;
  corimp::MatrixF a(n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const float z = normal(rng);
    for (int j = 0; j < 6; ++j) a(i, j) = std::tanh(z * (j - 2.5f) / 2 + 0.5f * normal(rng));
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Distance-correlation matrix speed", "bench_dcor"};
  long rows = 1000000, peer_rows = 4000;
  std::string python = "/usr/bin/python3", json_path;
  app.add_option("--rows", rows, "rows of the full run")->default_val(1000000);
  app.add_option("--peer-rows", peer_rows, "rows of the comparison with numpy's O(n^2) computation")->default_val(4000);
  app.add_option("--python", python, "python with numpy")->default_val("/usr/bin/python3");
  app.add_option("--json", json_path, "write the results as JSON");
  CLI11_PARSE(app, argc, argv);

  const corimp::MatrixF small = correlatedActions(peer_rows);
  auto start = std::chrono::steady_clock::now();
  const corimp::MatrixD ours = corimp::distanceCorrelationMatrix(small);
  const double our_small = corimp::bench::secondsSince(start);

  // numpy peer on the same matrix, passed through a temporary .npy-free text file.
  const std::string data_path = "/tmp/bench_dcor_input.txt";
  {
    std::ofstream out(data_path);
    out.precision(9);
    for (Eigen::Index i = 0; i < small.rows(); ++i)
      for (int j = 0; j < 6; ++j) out << small(i, j) << (j < 5 ? ' ' : '\n');
  }
  const std::string script =
      "import numpy as np, time, json, sys\n"
      "x = np.loadtxt(sys.argv[1], dtype=np.float32).astype(np.float64)\n"
      "t = time.perf_counter()\n"
      "def c(v):\n"
      "    d = np.abs(v[:, None] - v[None, :])\n"
      "    return d - d.mean(0)[None, :] - d.mean(1)[:, None] + d.mean()\n"
      "C = [c(x[:, j]) for j in range(x.shape[1])]\n"
      "m = [[float(np.sqrt(max(0, (C[i]*C[j]).mean() / np.sqrt((C[i]*C[i]).mean()*(C[j]*C[j]).mean()))))"
      " for j in range(len(C))] for i in range(len(C))]\n"
      "print(json.dumps({'seconds': time.perf_counter() - t, 'dcor': m}))\n";
  const std::string script_path = "/tmp/bench_dcor_peer.py";
  std::ofstream(script_path) << script;
  nlohmann::json peer;
  try {
    peer = corimp::bench::runPeer(python + " " + script_path + " " + data_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dcor: %s\n", e.what());
    return 1;
  }
  double max_diff = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) max_diff = std::max(max_diff, std::abs(peer["dcor"][i][j].get<double>() - ours(i, j)));
  const double peer_seconds = peer["seconds"].get<double>();
  std::printf("n=%ld x 6: corimp %.4f s, numpy O(n^2) %.3f s, ratio %.0fx, max |diff| %.2e\n", peer_rows, our_small,
              peer_seconds, peer_seconds / our_small, max_diff);

  const corimp::MatrixF big = correlatedActions(rows);
  start = std::chrono::steady_clock::now();
  const corimp::MatrixD full = corimp::distanceCorrelationMatrix(big);
  const double big_seconds = corimp::bench::secondsSince(start);
  std::printf("n=%ld x 6: corimp %.2f s for the %d pairs (numpy O(n^2) would need ~%.0f s and %.0f GB per matrix)\n",
              rows, big_seconds, 15, peer_seconds * double(rows) * rows / (double(peer_rows) * peer_rows),
              8.0 * rows * rows / 1e9);
  if (!json_path.empty())
    std::ofstream(json_path) << nlohmann::json{
        {"peer_rows", peer_rows},
        {"corimp_small_seconds", our_small},
        {"numpy_small_seconds", peer_seconds},
        {"max_abs_diff", max_diff},
        {"rows", rows},
        {"corimp_seconds",
         big_seconds}}.dump(2);
}
