#pragma once
// What every benchmark needs: a clock, the python peer run as a child process whose last JSON object is
// its result, and the GEMM rate of this machine measured in the same run (ours and OpenBLAS's), so each
// bench can say how close it comes to the hardware.
#include <cblas.h>
#include <sys/utsname.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "corimp/data/error.h"
#include "corimp/data/matrix.h"
#include "corimp/nn/kernel.h"
#include "corimp/nn/sgemm.h"

namespace corimp::bench {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// "AMD EPYC 9R45 (avx512f: yes), Linux 6.1.0-..., kernel avx512 (...)": every figure a bench prints says
/// which CPU, OS kernel and GEMM kernel family produced it (CORIMP_KERNEL forces one).
inline std::string machineLine() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "unknown CPU", flags;
  while (std::getline(cpuinfo, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    if (key == "model name" && model == "unknown CPU") model = line.substr(colon + 2);
    if (key == "flags" && flags.empty()) flags = " " + line.substr(colon + 1) + " ";
  }
  const bool avx512 = flags.find(" avx512f ") != std::string::npos;
  utsname os{};
  const std::string release = uname(&os) == 0 ? std::string(os.sysname) + " " + os.release : "unknown OS";
  return model + " (avx512f: " + (avx512 ? "yes" : "no") + "), " + release + ", " + nn::kernelSummary();
}

inline void printMachine() { std::printf("machine: %s\n", machineLine().c_str()); }

/// Runs `command` (a shell line) and returns the last JSON object it printed; throws with the whole
/// output when it printed none or exited non-zero.
inline nlohmann::json runPeer(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw Error("cannot run the peer: " + command);
  std::string output;
  char buffer[65536];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  const auto brace = output.rfind("\n{");
  const std::string last = output.substr(brace == std::string::npos ? 0 : brace + 1);
  if (status != 0 || last.empty() || last[0] != '{') throw Error("peer failed: " + command + "\n" + output);
  try {
    return nlohmann::json::parse(last);
  } catch (const std::exception&) {
    throw Error("peer printed no JSON result: " + command + "\n" + output);
  }
}

/// GFLOP/s of one n x n x n product c = a b^T (the layer-forward shape), best of `repeats`, by our GEMM
/// and by cblas_sgemm, with this process's OpenBLAS thread setting (which both follow).
struct GemmRates {
  double ours = 0.0;
  double openblas = 0.0;
};

inline GemmRates measureGemm(int n, int repeats) {
  const MatrixF a = MatrixF::Random(n, n), b = MatrixF::Random(n, n);
  MatrixF c(n, n);
  auto best = [&](auto&& gemm) {
    double fastest = 1e30;
    for (int i = 0; i < repeats; ++i) {
      const auto start = Clock::now();
      gemm(false, true, n, n, n, a.data(), n, b.data(), n, 0.0f, c.data(), n);
      fastest = std::min(fastest, secondsSince(start));
    }
    return 2.0 * n * n * static_cast<double>(n) / fastest / 1e9;
  };
  return {best(corimp::nn::sgemm), best(corimp::nn::sgemmBlas)};
}

}  // namespace corimp::bench
