// The AVX2 + FMA kernel family (compiled with -mavx2 -mfma; chosen on CPUs without AVX-512, such as
// AMD Zen 2).
//
// Register tile: 6 rows x 16 columns = 12 ymm accumulators, plus 2 for the B row and 1 for the
// broadcast A value: 15 of the 16 ymm registers (the BLIS Haswell sgemm tile). Cache blocks: a
// 256 x 16 sliver of B (16 KiB) stays in L1, 96 x 256 of A (96 KiB) in L2 (512 KiB on Zen 2).
#include <immintrin.h>

#include "portable_loops.h"

namespace corimp::nn {
namespace {

constexpr Index kMr = 6;
constexpr Index kNr = 16;

// In-register transpose of an 8 x 8 block (r[a][c] becomes r[c][a]).
inline void transpose8x8(__m256 r[8]) {
  __m256 t[8];
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm256_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm256_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 2; ++i) {
    r[4 * i + 0] = _mm256_shuffle_ps(t[4 * i + 0], t[4 * i + 2], 0x44);
    r[4 * i + 1] = _mm256_shuffle_ps(t[4 * i + 0], t[4 * i + 2], 0xEE);
    r[4 * i + 2] = _mm256_shuffle_ps(t[4 * i + 1], t[4 * i + 3], 0x44);
    r[4 * i + 3] = _mm256_shuffle_ps(t[4 * i + 1], t[4 * i + 3], 0xEE);
  }
  for (int k = 0; k < 4; ++k) {
    t[k] = _mm256_permute2f128_ps(r[k], r[4 + k], 0x20);
    t[4 + k] = _mm256_permute2f128_ps(r[k], r[4 + k], 0x31);
  }
  for (int i = 0; i < 8; ++i) r[i] = t[i];
}

// The transposed B operand (a layer's weights in the forward pass): 8 source rows x 8 values at a time
// through registers; partial slivers take the portable loop.
void packB(const float* b, Index ldb, bool transposed, Index k0, Index kc, Index j0, Index nc, Index first, Index last,
           float* out) {
  for (Index s = first; s < last; ++s) {
    const Index j = j0 + s * kNr;
    if (!transposed || j0 + nc - j < kNr) {
      packBPortable<kNr>(b, ldb, transposed, k0, kc, j0, nc, s, s + 1, out);
      continue;
    }
    float* dst = out + s * kc * kNr;
    Index p = 0;
    for (; p + 8 <= kc; p += 8) {
      for (Index half = 0; half < 2; ++half) {
        __m256 r[8];
        for (int q = 0; q < 8; ++q) r[q] = _mm256_loadu_ps(b + (j + 8 * half + q) * ldb + k0 + p);
        transpose8x8(r);
        for (int t = 0; t < 8; ++t) _mm256_store_ps(dst + (p + t) * kNr + 8 * half, r[t]);
      }
    }
    for (; p < kc; ++p) {
      for (Index q = 0; q < kNr; ++q) dst[p * kNr + q] = b[(j + q) * ldb + k0 + p];
    }
  }
}

void micro(Index kc, const float* __restrict ap, const float* __restrict bp, float* c, Index ldc, Index rows,
           Index cols, float beta) {
  __m256 acc[kMr][2];
#pragma GCC unroll 6
  for (int r = 0; r < kMr; ++r) acc[r][0] = acc[r][1] = _mm256_setzero_ps();
  for (Index p = 0; p < kc; ++p) {
    const __m256 b0 = _mm256_load_ps(bp);
    const __m256 b1 = _mm256_load_ps(bp + 8);
#pragma GCC unroll 6
    for (int r = 0; r < kMr; ++r) {
      const __m256 av = _mm256_broadcast_ss(ap + r);
      acc[r][0] = _mm256_fmadd_ps(av, b0, acc[r][0]);
      acc[r][1] = _mm256_fmadd_ps(av, b1, acc[r][1]);
    }
    ap += kMr;
    bp += kNr;
  }
  if (rows == kMr && cols == kNr) {
    const __m256 betav = _mm256_set1_ps(beta);
#pragma GCC unroll 6
    for (int r = 0; r < kMr; ++r) {
      float* row = c + r * ldc;
      __m256 v0 = acc[r][0];
      __m256 v1 = acc[r][1];
      if (beta != 0.0f) {
        v0 = _mm256_fmadd_ps(betav, _mm256_loadu_ps(row), v0);
        v1 = _mm256_fmadd_ps(betav, _mm256_loadu_ps(row + 8), v1);
      }
      _mm256_storeu_ps(row, v0);
      _mm256_storeu_ps(row + 8, v1);
    }
    return;
  }
  alignas(32) float tile[kMr * kNr];
  // unrolled like the loops above: an indexed access would keep acc in memory for the whole k loop
#pragma GCC unroll 6
  for (int r = 0; r < kMr; ++r) {
    _mm256_store_ps(tile + r * kNr, acc[r][0]);
    _mm256_store_ps(tile + r * kNr + 8, acc[r][1]);
  }
  storeTile<kMr, kNr>(tile, c, ldc, rows, cols, beta);
}

}  // namespace

const Kernels kAvx2Kernels =
    familyTable(KernelKind::Avx2, "AVX2+FMA GEMM, 6x16 register tile",
                {kMr, kNr, 256, 16 * kMr, packAPortable<kMr>, packB, micro}, thinProductPortable<8, 2, 4>);

}  // namespace corimp::nn
