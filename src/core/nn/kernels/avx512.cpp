// The AVX-512 kernel family (compiled with -mavx512f -mavx512dq -mavx2 -mfma; chosen only on CPUs that
// have them; DQ gives the dropout generator its 64-bit vector multiplies).
//
// Register tile: 12 rows x 32 columns = 24 zmm accumulators, plus 2 for the B row; the A value is a
// broadcast operand of the FMA itself. Cache blocks (BLIS naming): a KC x NR sliver of B (32 KiB) stays
// in L1 while MC x KC of A (96 KiB) streams from L2. Packing transposes 16 x 16 blocks in registers.
#include <immintrin.h>

#include "portable_loops.h"

namespace corimp::nn {
namespace {

constexpr Index kMr = 12;
constexpr Index kNr = 32;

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

inline __mmask16 firstLanes(Index count) {
  return count >= 16  ? static_cast<__mmask16>(0xFFFF)
         : count <= 0 ? static_cast<__mmask16>(0)
                      : static_cast<__mmask16>((1u << count) - 1u);
}

// dst[p * stride + q] = src[q * ld + p] for p < count and q < width (<= 16), zero for q >= rows: a
// block of source rows written down the columns of a packed sliver, 16 x 16 at a time.
void transposeInto(const float* src, Index ld, Index rows, Index count, float* dst, Index stride, Index width) {
  const __mmask16 store = firstLanes(width);
  Index p = 0;
  for (; p + 16 <= count; p += 16) {
    __m512 r[16];
    for (int q = 0; q < 16; ++q) r[q] = q < rows ? _mm512_loadu_ps(src + q * ld + p) : _mm512_setzero_ps();
    transpose16x16(r);
    for (int t = 0; t < 16; ++t) _mm512_mask_storeu_ps(dst + (p + t) * stride, store, r[t]);
  }
  for (; p < count; ++p) {
    for (Index q = 0; q < width; ++q) dst[p * stride + q] = q < rows ? src[q * ld + p] : 0.0f;
  }
}

void packB(const float* b, Index ldb, bool transposed, Index k0, Index kc, Index j0, Index nc, Index first, Index last,
           float* out) {
  for (Index s = first; s < last; ++s) {
    float* dst = out + s * kc * kNr;
    const Index j = j0 + s * kNr;
    const Index width = lesser(kNr, j0 + nc - j);
    if (!transposed) {
      const __mmask16 lo = firstLanes(width), hi = firstLanes(width - 16);
      for (Index p = 0; p < kc; ++p) {
        const float* src = b + (k0 + p) * ldb + j;
        _mm512_store_ps(dst + p * kNr, _mm512_maskz_loadu_ps(lo, src));
        _mm512_store_ps(dst + p * kNr + 16, _mm512_maskz_loadu_ps(hi, src + 16));
      }
    } else {
      // op(B)[p][j] = b[j][p]: source rows j .. j+31 go down the sliver's columns, 16 at a time.
      const float* src = b + j * ldb + k0;
      transposeInto(src, ldb, lesser(16, width), kc, dst, kNr, 16);
      transposeInto(src + (width > 16 ? 16 * ldb : 0), ldb, width > 16 ? width - 16 : 0, kc, dst + 16, kNr, 16);
    }
  }
}

void packA(const float* a, Index lda, bool transposed, Index i0, Index mc, Index k0, Index kc, float* out) {
  if (transposed) {
    packAPortable<kMr>(a, lda, true, i0, mc, k0, kc, out);
    return;
  }
  for (Index s = 0; s * kMr < mc; ++s) {
    const Index i = i0 + s * kMr;
    transposeInto(a + i * lda + k0, lda, lesser(kMr, i0 + mc - i), kc, out + s * kc * kMr, kMr, kMr);
  }
}

void micro(Index kc, const float* __restrict ap, const float* __restrict bp, float* c, Index ldc, Index rows,
           Index cols, float beta) {
  __m512 acc[kMr][2];
#pragma GCC unroll 12
  for (int r = 0; r < kMr; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_ps();
  for (Index p = 0; p < kc; ++p) {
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
  const __mmask16 lo = firstLanes(cols), hi = firstLanes(cols - 16);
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

}  // namespace

const Kernels kAvx512Kernels =
    familyTable(KernelKind::Avx512, "AVX-512F GEMM, 12x32 register tile", {kMr, kNr, 256, 8 * kMr, packA, packB, micro},
                thinProductPortable<16, 4, 4>);

}  // namespace corimp::nn
