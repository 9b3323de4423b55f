#include "corimp/nn/sgemm.h"

#include <cblas.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "kernels/kernels.h"
#include "parallel.h"

namespace corimp::nn {

void sgemmBlas(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
               std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc) {
  cblas_sgemm(CblasRowMajor, transposeA ? CblasTrans : CblasNoTrans, transposeB ? CblasTrans : CblasNoTrans,
              static_cast<blasint>(m), static_cast<blasint>(n), static_cast<blasint>(k), 1.0f, a,
              static_cast<blasint>(lda), b, static_cast<blasint>(ldb), beta, c, static_cast<blasint>(ldc));
}

namespace {

// Below this many rows packing B costs as much as the product, and below this many columns most of a
// register tile would be padding: such products are matrix-vector work (a network's input or output
// layer, a single row of the live repair), done by the family's thin kernel on the calling thread.
constexpr std::ptrdiff_t kMinRows = 8;
constexpr std::ptrdiff_t kMinCols = 16;
// Below this many multiply-adds (about 0.1 ms on one core) a second thread costs more than it saves.
// The RL networks' 256 x 256 x 256 products are above it: split, they gave TD3+BC 20% more updates/s
// (AVX2 and AVX-512 alike) on top of the two critics' own threads (nn::runPair).
constexpr double kMinParallelWork = 1.0e7;
// Columns of B packed at once: the whole k extent of up to this many floats (16 MiB, well inside L3),
// so that threads synchronise once per panel rather than once per k block.
constexpr std::ptrdiff_t kPanelFloats = std::ptrdiff_t{1} << 22;
constexpr std::ptrdiff_t kMaxPanelColumns = 2048;

struct Operand {
  const float* data;
  std::ptrdiff_t ld;
  bool transposed;
};

// Grow-only 64-byte-aligned scratch, one per thread, so steady-state calls never allocate.
float* threadScratch(std::vector<float>& buffer, std::ptrdiff_t floats) {
  const auto needed = static_cast<std::size_t>(floats + 16);
  if (buffer.size() < needed) buffer.resize(needed);
  auto address = reinterpret_cast<std::uintptr_t>(buffer.data());
  return reinterpret_cast<float*>((address + 63) & ~std::uintptr_t{63});
}

std::ptrdiff_t panelColumns(const GemmKernel& g, std::ptrdiff_t k) {
  const std::ptrdiff_t fit = kPanelFloats / std::max<std::ptrdiff_t>(k, 1) / g.nr * g.nr;
  return std::max(g.nr, std::min(kMaxPanelColumns / g.nr * g.nr, fit));
}

float* packedABuffer(const GemmKernel& g) {
  thread_local std::vector<float> buffer;
  return threadScratch(buffer, g.mc * g.kc);
}

float* packedBBuffer(const GemmKernel& g, std::ptrdiff_t k) {
  thread_local std::vector<float> buffer;
  return threadScratch(buffer, std::max<std::ptrdiff_t>(k, 1) * panelColumns(g, k));
}

// Rows per block of C: the family's cache block, or less, so that the blocks come in a multiple of the
// thread count (256 rows on two threads: 4 blocks of 66 / 72 rather than 96, 96, 64). The blocking
// changes no bit: each element is summed over the same k blocks in the same order whatever its block.
std::ptrdiff_t rowBlock(const GemmKernel& g, std::ptrdiff_t m, int threads) {
  std::ptrdiff_t blocks = (m + g.mc - 1) / g.mc;
  blocks = (blocks + threads - 1) / threads * threads;
  const std::ptrdiff_t rows = (m + blocks - 1) / blocks;
  return std::min(g.mc, (rows + g.mr - 1) / g.mr * g.mr);
}

// Rows [ic, ic + mc) of C = op(A) op(B) + beta C for one packed column panel (all of k; k block pc at
// offset pc * slivers * NR in panelB). Each element of C is summed by one thread, k block after k
// block in the same order, whatever the number of threads: the result has the same bits.
void multiplyRowBlock(const GemmKernel& g, const Operand& a, std::ptrdiff_t ic, std::ptrdiff_t mc, std::ptrdiff_t k,
                      float beta, const float* panelB, std::ptrdiff_t jc, std::ptrdiff_t nc, float* c,
                      std::ptrdiff_t ldc) {
  float* packedA = packedABuffer(g);
  const std::ptrdiff_t slivers = (nc + g.nr - 1) / g.nr;
  for (std::ptrdiff_t pc = 0; pc < k; pc += g.kc) {
    const std::ptrdiff_t kc = std::min(g.kc, k - pc);
    const float blockBeta = pc == 0 ? beta : 1.0f;
    const float* panelBlock = panelB + pc * slivers * g.nr;
    g.packA(a.data, a.ld, a.transposed, ic, mc, pc, kc, packedA);
    for (std::ptrdiff_t s = 0; s < slivers; ++s) {
      const std::ptrdiff_t cols = std::min(g.nr, nc - s * g.nr);
      for (std::ptrdiff_t ir = 0; ir < mc; ir += g.mr) {
        g.micro(kc, packedA + ir * kc, panelBlock + s * kc * g.nr, c + (ic + ir) * ldc + jc + s * g.nr, ldc,
                std::min(g.mr, mc - ir), cols, blockBeta);
      }
    }
  }
}

// The whole product, column panel by column panel. With a thread team (`team`: inside `omp parallel`)
// the slivers of B and the row blocks of C are handed out dynamically, a few at a time: a thread that
// the OS deschedules mid-product (common on a loaded 2-core machine) then delays the others by one
// small block at most, where a fixed half each made them wait for its whole half. Without one the
// loops are plain: an `omp for` there would bind to whatever team the caller is in (runPair's).
void runBlocks(const GemmKernel& g, const Operand& a, const Operand& b, std::ptrdiff_t m, std::ptrdiff_t n,
               std::ptrdiff_t k, float beta, float* c, std::ptrdiff_t ldc, float* panelB, bool team) {
  const std::ptrdiff_t panel = panelColumns(g, k);
  const std::ptrdiff_t mc = rowBlock(g, m, team ? omp_get_num_threads() : 1);
  for (std::ptrdiff_t jc = 0; jc < n; jc += panel) {
    const std::ptrdiff_t nc = std::min(panel, n - jc);
    const std::ptrdiff_t slivers = (nc + g.nr - 1) / g.nr;
    const auto packSliver = [&](std::ptrdiff_t s) {
      for (std::ptrdiff_t pc = 0; pc < k; pc += g.kc) {
        g.packB(b.data, b.ld, b.transposed, pc, std::min(g.kc, k - pc), jc, nc, s, s + 1, panelB + pc * slivers * g.nr);
      }
    };
    const auto multiplyBlock = [&](std::ptrdiff_t ic) {
      multiplyRowBlock(g, a, ic, std::min(mc, m - ic), k, beta, panelB, jc, nc, c, ldc);
    };
    if (!team) {
      for (std::ptrdiff_t s = 0; s < slivers; ++s) packSliver(s);
      for (std::ptrdiff_t ic = 0; ic < m; ic += mc) multiplyBlock(ic);
      continue;
    }
#pragma omp for schedule(dynamic, 2)
    for (std::ptrdiff_t s = 0; s < slivers; ++s) packSliver(s);
      // (implicit barrier: the panel is complete)
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t ic = 0; ic < m; ic += mc) multiplyBlock(ic);
    // (implicit barrier: nobody multiplies with the panel any more)
  }
}

}  // namespace

void sgemm(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
           std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc) {
  if (m <= 0 || n <= 0) return;
  const Kernels& family = kernels();
  if (m < kMinRows || n < kMinCols || k <= 0) {
    family.thinProduct(transposeA, transposeB, m, n, std::max<std::ptrdiff_t>(k, 0), a, lda, b, ldb, beta, c, ldc);
    return;
  }
  const GemmKernel& g = family.gemm;
  const Operand opA{a, lda, transposeA};
  const Operand opB{b, ldb, transposeB};
  float* panelB = packedBBuffer(g, k);
  const double work = static_cast<double>(m) * static_cast<double>(n) * static_cast<double>(k);
  const int threads = work < kMinParallelWork ? 1 : teamSize();
  if (threads == 1) {
    runBlocks(g, opA, opB, m, n, k, beta, c, ldc, panelB, false);
    return;
  }
#pragma omp parallel num_threads(threads)
  runBlocks(g, opA, opB, m, n, k, beta, c, ldc, panelB, true);
}

}  // namespace corimp::nn
