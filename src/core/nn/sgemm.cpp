#include "corimp/nn/sgemm.h"

#include <cblas.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "corimp/data/matrix.h"
#include "parallel.h"

#ifdef __AVX512F__
#include <immintrin.h>
#endif

namespace corimp::nn {

void sgemmBlas(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k,
               const float* a, std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c,
               std::ptrdiff_t ldc) {
  cblas_sgemm(CblasRowMajor, transposeA ? CblasTrans : CblasNoTrans, transposeB ? CblasTrans : CblasNoTrans,
              static_cast<blasint>(m), static_cast<blasint>(n), static_cast<blasint>(k), 1.0f, a,
              static_cast<blasint>(lda), b, static_cast<blasint>(ldb), beta, c, static_cast<blasint>(ldc));
}

namespace {

// Products too thin for the 12 x 32 register tile (m < 8 or n < 16: a network's input or output layer,
// a single row of the live repair) are matrix-vector work, done here by Eigen's kernels on the calling
// thread. OpenBLAS would do them as well, but its thread pool then spins (sched_yield) against our
// OpenMP team for the same two cores: 20% of a CORIMP training step went to that.
void thinProduct(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k,
                 const float* a, std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c,
                 std::ptrdiff_t ldc) {
  using Stride = Eigen::OuterStride<>;
  const Eigen::Map<const MatrixF, 0, Stride> matrixA(a, transposeA ? k : m, transposeA ? m : k, Stride(lda));
  const Eigen::Map<const MatrixF, 0, Stride> matrixB(b, transposeB ? n : k, transposeB ? k : n, Stride(ldb));
  Eigen::Map<MatrixF, 0, Stride> matrixC(c, m, n, Stride(ldc));
  if (beta == 0.0f) {
    matrixC.setZero();  // never read c when beta is 0, even if it holds NaN
  } else if (beta != 1.0f) {
    matrixC *= beta;
  }
  if (k <= 0) return;
  if (!transposeA && !transposeB) {
    matrixC.noalias() += matrixA * matrixB;
  } else if (!transposeA) {
    matrixC.noalias() += matrixA * matrixB.transpose();
  } else if (!transposeB) {
    matrixC.noalias() += matrixA.transpose() * matrixB;
  } else {
    matrixC.noalias() += matrixA.transpose() * matrixB.transpose();
  }
}

}  // namespace

#ifndef __AVX512F__

void sgemm(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
           std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc) {
  if (m <= 0 || n <= 0) return;
  if (m < 8 || n < 16 || k <= 0) {
    thinProduct(transposeA, transposeB, m, n, k, a, lda, b, ldb, beta, c, ldc);
  } else {
    sgemmBlas(transposeA, transposeB, m, n, k, a, lda, b, ldb, beta, c, ldc);
  }
}

#else

namespace {

// Register tile: 12 rows x 32 columns = 24 zmm accumulators, plus 2 for the B row; the A value is a
// broadcast operand of the FMA itself. Cache blocks (BLIS naming): a KC x NR sliver of B (32 KiB) stays
// in L1 while MC x KC of A (96 KiB) streams from L2; the packed KC x NC panel of B lives in L3.
constexpr std::ptrdiff_t kMr = 12;
constexpr std::ptrdiff_t kNr = 32;
constexpr std::ptrdiff_t kKc = 256;
constexpr std::ptrdiff_t kMc = 8 * kMr;
constexpr std::ptrdiff_t kNc = 2048;

// Below this many rows packing B costs as much as the product, and below this many columns most of the
// 32-wide register tile would be padding: such products go to thinProduct.
constexpr std::ptrdiff_t kMinRows = 8;
constexpr std::ptrdiff_t kMinCols = 16;
// Below this many multiply-adds (about 0.2 ms on one core) a second thread costs more than it saves:
// the RL networks' 256-wide layers stay on one thread, CORIMP's 1024-wide ones split.
constexpr double kMinParallelWork = 3.2e7;

struct Operand {
  const float* data;
  std::ptrdiff_t ld;
  bool transposed;
};

// In-register transpose of a 16 x 16 block: r[a][c] becomes r[c][a]. Three rounds: interleave row
// pairs, gather 4 x 4 blocks within 128-bit lanes, then move the lanes.
inline void transpose16x16(__m512 r[16]) {
  __m512 t[16];
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  // r[4i + k], lane L: column 4L + k of rows 4i .. 4i+3
  for (int i = 0; i < 4; ++i) {
    r[4 * i + 0] = _mm512_shuffle_ps(t[4 * i + 0], t[4 * i + 2], 0x44);
    r[4 * i + 1] = _mm512_shuffle_ps(t[4 * i + 0], t[4 * i + 2], 0xEE);
    r[4 * i + 2] = _mm512_shuffle_ps(t[4 * i + 1], t[4 * i + 3], 0x44);
    r[4 * i + 3] = _mm512_shuffle_ps(t[4 * i + 1], t[4 * i + 3], 0xEE);
  }
  for (int k = 0; k < 4; ++k) {
    const __m512 u0 = _mm512_shuffle_f32x4(r[k], r[4 + k], 0x44), u1 = _mm512_shuffle_f32x4(r[k], r[4 + k], 0xEE);
    const __m512 v0 = _mm512_shuffle_f32x4(r[8 + k], r[12 + k], 0x44);
    const __m512 v1 = _mm512_shuffle_f32x4(r[8 + k], r[12 + k], 0xEE);
    t[k] = _mm512_shuffle_f32x4(u0, v0, 0x88);
    t[4 + k] = _mm512_shuffle_f32x4(u0, v0, 0xDD);
    t[8 + k] = _mm512_shuffle_f32x4(u1, v1, 0x88);
    t[12 + k] = _mm512_shuffle_f32x4(u1, v1, 0xDD);
  }
  for (int i = 0; i < 16; ++i) r[i] = t[i];
}

// dst[p * stride + q] = src[q * ld + p] for p < count and q < width (<= 16), zero for q >= rows: a
// block of source rows written down the columns of a packed sliver, 16 x 16 at a time.
void transposeInto(const float* src, std::ptrdiff_t ld, std::ptrdiff_t rows, std::ptrdiff_t count, float* dst,
                   std::ptrdiff_t stride, std::ptrdiff_t width) {
  const auto store = static_cast<__mmask16>((1u << width) - 1u);
  std::ptrdiff_t p = 0;
  for (; p + 16 <= count; p += 16) {
    __m512 r[16];
    for (int q = 0; q < 16; ++q) r[q] = q < rows ? _mm512_loadu_ps(src + q * ld + p) : _mm512_setzero_ps();
    transpose16x16(r);
    for (int t = 0; t < 16; ++t) _mm512_mask_storeu_ps(dst + (p + t) * stride, store, r[t]);
  }
  for (; p < count; ++p) {
    for (std::ptrdiff_t q = 0; q < width; ++q) dst[p * stride + q] = q < rows ? src[q * ld + p] : 0.0f;
  }
}

// Packs op(B)[k0:k0+kc, j0:j0+nc] as ceil(nc/NR) slivers, each kc rows of NR contiguous values,
// zero-padded past nc. Slivers [first, last) only, so threads can share the work.
void packB(const Operand& b, std::ptrdiff_t k0, std::ptrdiff_t kc, std::ptrdiff_t j0, std::ptrdiff_t nc,
           std::ptrdiff_t first, std::ptrdiff_t last, float* out) {
  for (std::ptrdiff_t s = first; s < last; ++s) {
    float* dst = out + s * kc * kNr;
    const std::ptrdiff_t j = j0 + s * kNr;
    const std::ptrdiff_t width = std::min(kNr, j0 + nc - j);
    if (!b.transposed) {
      const __mmask16 lo = width >= 16 ? 0xFFFF : static_cast<__mmask16>((1u << width) - 1u);
      const __mmask16 hi = width >= 32 ? 0xFFFF : width > 16 ? static_cast<__mmask16>((1u << (width - 16)) - 1u) : 0;
      for (std::ptrdiff_t p = 0; p < kc; ++p) {
        const float* src = b.data + (k0 + p) * b.ld + j;
        _mm512_store_ps(dst + p * kNr, _mm512_maskz_loadu_ps(lo, src));
        _mm512_store_ps(dst + p * kNr + 16, _mm512_maskz_loadu_ps(hi, src + 16));
      }
    } else {
      // op(B)[p][j] = b[j][p]: source rows j .. j+31 go down the sliver's columns, 16 at a time.
      const float* src = b.data + j * b.ld + k0;
      transposeInto(src, b.ld, std::min<std::ptrdiff_t>(16, width), kc, dst, kNr, 16);
      transposeInto(src + (width > 16 ? 16 * b.ld : 0), b.ld, std::max<std::ptrdiff_t>(0, width - 16), kc, dst + 16,
                    kNr, 16);
    }
  }
}

// Packs op(A)[i0:i0+mc, k0:k0+kc] as ceil(mc/MR) slivers, each kc columns of MR contiguous values,
// zero-padded past mc.
void packA(const Operand& a, std::ptrdiff_t i0, std::ptrdiff_t mc, std::ptrdiff_t k0, std::ptrdiff_t kc, float* out) {
  for (std::ptrdiff_t s = 0; s * kMr < mc; ++s) {
    float* dst = out + s * kc * kMr;
    const std::ptrdiff_t i = i0 + s * kMr;
    const std::ptrdiff_t height = std::min(kMr, i0 + mc - i);
    if (a.transposed) {
      // op(A)[i][p] = a[p][i]: MR contiguous values per column.
      for (std::ptrdiff_t p = 0; p < kc; ++p) {
        const float* src = a.data + (k0 + p) * a.ld + i;
        for (std::ptrdiff_t r = 0; r < kMr; ++r) dst[p * kMr + r] = r < height ? src[r] : 0.0f;
      }
    } else {
      transposeInto(a.data + i * a.ld + k0, a.ld, height, kc, dst, kMr, kMr);
    }
  }
}

// c[0:rows, 0:cols] = beta * c + (packed A sliver) * (packed B sliver). beta == 0 never reads c.
inline void kernel(std::ptrdiff_t kc, const float* __restrict ap, const float* __restrict bp, float* c,
                   std::ptrdiff_t ldc, std::ptrdiff_t rows, std::ptrdiff_t cols, float beta) {
  __m512 acc[kMr][2];
#pragma GCC unroll 12
  for (int r = 0; r < kMr; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_ps();
  for (std::ptrdiff_t p = 0; p < kc; ++p) {
    const __m512 b0 = _mm512_load_ps(bp);
    const __m512 b1 = _mm512_load_ps(bp + 16);
#pragma GCC unroll 12
    for (int r = 0; r < kMr; ++r) {
      const __m512 av = _mm512_set1_ps(ap[r]);
      acc[r][0] = _mm512_fmadd_ps(av, b0, acc[r][0]);
      acc[r][1] = _mm512_fmadd_ps(av, b1, acc[r][1]);
    }
    ap += kMr;
    bp += kNr;
  }
  const __mmask16 lo = cols >= 16 ? 0xFFFF : static_cast<__mmask16>((1u << cols) - 1u);
  const __mmask16 hi = cols >= 32 ? 0xFFFF : cols > 16 ? static_cast<__mmask16>((1u << (cols - 16)) - 1u) : 0;
  const __m512 betav = _mm512_set1_ps(beta);
#pragma GCC unroll 12
  for (int r = 0; r < kMr; ++r) {
    if (r >= rows) break;
    float* row = c + r * ldc;
    __m512 v0 = acc[r][0];
    __m512 v1 = acc[r][1];
    if (beta != 0.0f) {
      v0 = _mm512_fmadd_ps(betav, _mm512_maskz_loadu_ps(lo, row), v0);
      v1 = _mm512_fmadd_ps(betav, _mm512_maskz_loadu_ps(hi, row + 16), v1);
    }
    _mm512_mask_storeu_ps(row, lo, v0);
    _mm512_mask_storeu_ps(row + 16, hi, v1);
  }
}

// Grow-only 64-byte-aligned scratch, one per thread, so steady-state calls never allocate.
float* threadScratch(std::vector<float>& buffer, std::ptrdiff_t floats) {
  const auto needed = static_cast<std::size_t>(floats + 16);
  if (buffer.size() < needed) buffer.resize(needed);
  auto address = reinterpret_cast<std::uintptr_t>(buffer.data());
  return reinterpret_cast<float*>((address + 63) & ~std::uintptr_t{63});
}

float* packedABuffer() {
  thread_local std::vector<float> buffer;
  return threadScratch(buffer, kMc * kKc);
}

// Columns of B packed at once: the whole k extent of up to this many floats (16 MiB, well inside L3),
// so that threads synchronise once per panel rather than once per k block.
constexpr std::ptrdiff_t kPanelFloats = std::ptrdiff_t{1} << 22;

std::ptrdiff_t panelColumns(std::ptrdiff_t k) {
  const std::ptrdiff_t fit = kPanelFloats / std::max<std::ptrdiff_t>(k, 1) / kNr * kNr;
  return std::max(kNr, std::min(kNc, fit));
}

float* packedBBuffer(std::ptrdiff_t k) {
  thread_local std::vector<float> buffer;
  return threadScratch(buffer, std::max<std::ptrdiff_t>(k, 1) * panelColumns(k));
}

// Rows [ic, ic + mc) of C = op(A) op(B) + beta C for one packed column panel (all of k; k block pc at
// offset pc * slivers * NR in panelB).
void multiplyRowBlock(const Operand& a, std::ptrdiff_t ic, std::ptrdiff_t mc, std::ptrdiff_t k, float beta,
                      const float* panelB, std::ptrdiff_t jc, std::ptrdiff_t nc, float* c, std::ptrdiff_t ldc) {
  float* packedA = packedABuffer();
  const std::ptrdiff_t slivers = (nc + kNr - 1) / kNr;
  for (std::ptrdiff_t pc = 0; pc < k; pc += kKc) {
    const std::ptrdiff_t kc = std::min(kKc, k - pc);
    const float blockBeta = pc == 0 ? beta : 1.0f;
    const float* panelBlock = panelB + pc * slivers * kNr;
    packA(a, ic, mc, pc, kc, packedA);
    for (std::ptrdiff_t s = 0; s < slivers; ++s) {
      const std::ptrdiff_t cols = std::min(kNr, nc - s * kNr);
      for (std::ptrdiff_t ir = 0; ir < mc; ir += kMr) {
        kernel(kc, packedA + ir * kc, panelBlock + s * kc * kNr, c + (ic + ir) * ldc + jc + s * kNr, ldc,
               std::min(kMr, mc - ir), cols, blockBeta);
      }
    }
  }
}

// The whole product, column panel by column panel. With a thread team (inside `omp parallel`) the
// slivers of B and the row blocks of C are handed out dynamically, a few at a time: a thread that the
// OS deschedules mid-product (common on a loaded 2-core machine) then delays the others by one small
// block at most, where a fixed half each made them wait for its whole half.
void runBlocks(const Operand& a, const Operand& b, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, float beta,
               float* c, std::ptrdiff_t ldc, float* panelB) {
  const std::ptrdiff_t panel = panelColumns(k);
  for (std::ptrdiff_t jc = 0; jc < n; jc += panel) {
    const std::ptrdiff_t nc = std::min(panel, n - jc);
    const std::ptrdiff_t slivers = (nc + kNr - 1) / kNr;
#pragma omp for schedule(dynamic, 2)
    for (std::ptrdiff_t s = 0; s < slivers; ++s) {
      for (std::ptrdiff_t pc = 0; pc < k; pc += kKc) {
        packB(b, pc, std::min(kKc, k - pc), jc, nc, s, s + 1, panelB + pc * slivers * kNr);
      }
    }
    // (implicit barrier: the panel is complete)
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t ic = 0; ic < m; ic += kMc) {
      multiplyRowBlock(a, ic, std::min(kMc, m - ic), k, beta, panelB, jc, nc, c, ldc);
    }
    // (implicit barrier: nobody multiplies with the panel any more)
  }
}

}  // namespace

void sgemm(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
           std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc) {
  if (m <= 0 || n <= 0) return;
  if (m < kMinRows || n < kMinCols || k <= 0) {
    thinProduct(transposeA, transposeB, m, n, k, a, lda, b, ldb, beta, c, ldc);
    return;
  }
  const Operand opA{a, lda, transposeA};
  const Operand opB{b, ldb, transposeB};
  float* panelB = packedBBuffer(k);
  const double work = static_cast<double>(m) * static_cast<double>(n) * static_cast<double>(k);
  const int threads = work < kMinParallelWork ? 1 : teamSize();
  if (threads == 1) {
    runBlocks(opA, opB, m, n, k, beta, c, ldc, panelB);  // the omp for loops run serially outside a team
    return;
  }
#pragma omp parallel num_threads(threads)
  runBlocks(opA, opB, m, n, k, beta, c, ldc, panelB);
}

#endif

}  // namespace corimp::nn
