// Our GEMM (nn/sgemm) against OpenBLAS cblas_sgemm on the layer shapes of the project's networks, in
// the same process and run, at 1 and 2 threads, for every kernel family this CPU runs (or the one
// given by --kernel). Prints GFLOP/s of each and the ratio.
#include <cblas.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "bench_util.h"
#include "corimp/nn/kernel.h"
#include "corimp/nn/sgemm.h"

namespace {

struct Shape {
  const char* what;
  bool transposeA, transposeB;
  std::ptrdiff_t m, n, k;
};

using Gemm = void (*)(bool, bool, std::ptrdiff_t, std::ptrdiff_t, std::ptrdiff_t, const float*, std::ptrdiff_t,
                      const float*, std::ptrdiff_t, float, float*, std::ptrdiff_t);

// Best-of-5 GFLOP/s, each sample repeating the product until ~0.1 s has passed.
double rate(Gemm gemm, const Shape& s, const std::vector<float>& a, const std::vector<float>& b,
            std::vector<float>& c) {
  const std::ptrdiff_t lda = s.transposeA ? s.m : s.k, ldb = s.transposeB ? s.k : s.n;
  const double flops = 2.0 * static_cast<double>(s.m) * static_cast<double>(s.n) * static_cast<double>(s.k);
  double best = 0.0;
  for (int sample = 0; sample < 5; ++sample) {
    int reps = 0;
    const auto start = std::chrono::steady_clock::now();
    double elapsed = 0.0;
    do {
      gemm(s.transposeA, s.transposeB, s.m, s.n, s.k, a.data(), lda, b.data(), ldb, 0.0f, c.data(), s.n);
      ++reps;
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    } while (elapsed < 0.1);
    best = std::max(best, flops * reps / elapsed / 1e9);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Our GEMM (each kernel family) against OpenBLAS cblas_sgemm on the networks' layer shapes"};
  std::string only;
  app.add_option("--kernel", only, "only this family: generic, avx2 or avx512 (default: every one the CPU runs)");
  CLI11_PARSE(app, argc, argv);
  corimp::bench::printMachine();
  std::vector<corimp::nn::KernelKind> families;
  for (corimp::nn::KernelKind kind : corimp::nn::supportedKernels()) {
    if (only.empty() || only == corimp::nn::kernelName(kind)) families.push_back(kind);
  }
  if (families.empty()) {
    std::fprintf(stderr, "bench_sgemm: --kernel %s: not a family this CPU runs\n", only.c_str());
    return 1;
  }
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  std::printf("OPENBLAS_CORETYPE=%s\n", coretype != nullptr ? coretype : "(unset)");
  const Shape shapes[] = {
      {"1024^3 (reference)", false, false, 1024, 1024, 1024},
      {"CORIMP fwd 1024x1024 layer, batch 1024", false, true, 1024, 1024, 1024},
      {"CORIMP dW 1024x1024, batch 1024", true, false, 1024, 1024, 1024},
      {"CORIMP dX 1024x1024, batch 1024", false, false, 1024, 1024, 1024},
      {"RL fwd 256x256 layer, batch 256", false, true, 256, 256, 256},
      {"RL dW 256x256, batch 256", true, false, 256, 256, 256},
      {"RL fwd 23->256 (critic input), batch 256", false, true, 256, 256, 23},
      {"RL fwd 256->1 (critic head), batch 256", false, true, 256, 1, 256},
  };
  std::mt19937 rng(0);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (corimp::nn::KernelKind family : families)
    for (int threads : {1, 2}) {
      corimp::nn::useKernel(family);
      openblas_set_num_threads(threads);
      std::printf("\n%s, %d thread(s)   %-44s %8s %8s %6s\n", corimp::nn::kernelName(family), threads, "shape", "ours",
                  "OpenBLAS", "ratio");
      for (const Shape& s : shapes) {
        std::vector<float> a(static_cast<std::size_t>(s.m * s.k)), b(static_cast<std::size_t>(s.k * s.n)),
            c(static_cast<std::size_t>(s.m * s.n));
        for (float& x : a) x = uniform(rng);
        for (float& x : b) x = uniform(rng);
        const double ours = rate(corimp::nn::sgemm, s, a, b, c);
        const double blas = rate(corimp::nn::sgemmBlas, s, a, b, c);
        std::printf("%-4s %dx%dx%d %-44s %8.1f %8.1f %5.2fx\n",
                    s.transposeA ? (s.transposeB ? "TT" : "TN") : (s.transposeB ? "NT" : "NN"), static_cast<int>(s.m),
                    static_cast<int>(s.n), static_cast<int>(s.k), s.what, ours, blas, ours / blas);
      }
    }
  return 0;
}
