// Read and write of a D4RL-shaped halfcheetah file (obs 17, actions 6, infos 9 + 9) against h5py doing
// the same in the same run (bench/peer_hdf5_h5py.py); prints rows/s of both sides and the ratio.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bench_util.h"
#include "corimp/data/hdf5_dataset.h"

namespace {

corimp::Transitions halfcheetahShaped(Eigen::Index n) {
  corimp::Transitions t;
  t.observations = corimp::MatrixF::Random(n, 17);
  t.actions = corimp::MatrixF::Random(n, 6);
  t.rewards = corimp::VectorF::Random(n);
  t.terminals = corimp::FlagVector::Zero(n);
  t.timeouts = corimp::FlagVector::Zero(n);
  for (Eigen::Index i = 999; i < n; i += 1000) t.timeouts[i] = 1;
  t.next_observations = corimp::MatrixF::Random(n, 17);
  t.action_mask = corimp::ActionMask::Ones(n, 6);
  t.qpos = corimp::MatrixF::Random(n, 9);
  t.qvel = corimp::MatrixF::Random(n, 9);
  return t;
}

nlohmann::json runPeer(const std::string& python, const std::string& source, const std::string& path, int gzip) {
  const std::string command = python + " " + CORIMP_BENCH_DIR "/peer_hdf5_h5py.py --source " + source + " --path " +
                              path + " --gzip " + std::to_string(gzip);
  return corimp::bench::runPeer(command);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"HDF5 dataset read/write: corimp against h5py", "bench_hdf5_io"};
  long rows = 1000000;
  std::string dir = std::filesystem::temp_directory_path().string(), python = "/usr/bin/python3", json_path;
  app.add_option("--rows", rows, "rows of the file")->default_val(1000000);
  app.add_option("--dir", dir, "where to write the files");
  app.add_option("--python", python, "python with h5py")->default_val("/usr/bin/python3");
  app.add_option("--json", json_path, "write the results as JSON");
  CLI11_PARSE(app, argc, argv);

  const corimp::Transitions data = halfcheetahShaped(rows);
  nlohmann::json results = nlohmann::json::array();
  std::printf("%-6s %-6s %14s %14s %8s\n", "gzip", "op", "corimp rows/s", "h5py rows/s", "ratio");
  const std::string source = dir + "/bench_corimp_source.hdf5";  // the arrays h5py writes too
  corimp::writeDataset(source, data);
  for (int gzip : {0, 4}) {
    const std::string ours = dir + "/bench_corimp_" + std::to_string(gzip) + ".hdf5";
    const std::string theirs = dir + "/bench_h5py_" + std::to_string(gzip) + ".hdf5";
    auto start = std::chrono::steady_clock::now();
    corimp::writeDataset(ours, data, {gzip, 0});
    const double write_seconds = corimp::bench::secondsSince(start);
    start = std::chrono::steady_clock::now();
    const corimp::Transitions back = corimp::readDataset(ours);
    const double read_seconds = corimp::bench::secondsSince(start);
    if (back.rows() != rows) return 1;
    const nlohmann::json peer = runPeer(python, source, theirs, gzip);
    for (const auto& [op, mine, other] : {std::tuple{"write", write_seconds, peer["write_seconds"].get<double>()},
                                          std::tuple{"read", read_seconds, peer["read_seconds"].get<double>()}}) {
      std::printf("%-6d %-6s %14.0f %14.0f %7.2fx\n", gzip, op, rows / mine, rows / other, other / mine);
      results.push_back({{"gzip", gzip},
                         {"op", op},
                         {"corimp_rows_per_s", rows / mine},
                         {"h5py_rows_per_s", rows / other},
                         {"ratio", other / mine}});
    }
    std::filesystem::remove(ours);
    std::filesystem::remove(theirs);
  }
  std::filesystem::remove(source);
  std::printf("(read includes corimp's validation: shapes, NaN scan; h5py's read does no checks)\n");
  if (!json_path.empty()) std::ofstream(json_path) << nlohmann::json{{"rows", rows}, {"results", results}}.dump(2);
}
