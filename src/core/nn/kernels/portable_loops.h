#pragma once
// Private to the kernel families: the loops every family shares, written once in plain C++ and
// compiled by each family's unit with its own target flags (the compiler vectorises them to that
// family's width). Everything here is in an anonymous namespace: each unit gets its own copy, with
// internal linkage, so no copy can stand in for another's at link time (see kernels.h).
//
// No std:: or Eigen functions here, not even std::min: they are inline functions with external
// linkage.

#include <cstddef>
#include <cstdint>

#include "kernels.h"

namespace corimp::nn {
namespace {

using Index = std::ptrdiff_t;

inline Index lesser(Index a, Index b) { return a < b ? a : b; }

// beta * c + acc rounded once where the family has FMA, as its full register tiles store it: a
// partial tile's element then gets the same bits as it would in a full one.
inline float fusedMultiplyAdd(float a, float b, float c) {
#ifdef __FMA__
  return __builtin_fmaf(a, b, c);
#else
  return a * b + c;
#endif
}

// ---- GEMM packing (the layouts GemmKernel documents) -------------------------------------------------

template <Index Mr>
void packAPortable(const float* a, Index lda, bool transposed, Index i0, Index mc, Index k0, Index kc, float* out) {
  for (Index s = 0; s * Mr < mc; ++s) {
    float* dst = out + s * kc * Mr;
    const Index i = i0 + s * Mr;
    const Index height = lesser(Mr, i0 + mc - i);
    if (transposed) {  // op(A)[i][p] = a[p][i]: Mr contiguous values per column
      for (Index p = 0; p < kc; ++p) {
        const float* src = a + (k0 + p) * lda + i;
        for (Index r = 0; r < Mr; ++r) dst[p * Mr + r] = r < height ? src[r] : 0.0f;
      }
    } else {  // rows of A go down the sliver's columns
      for (Index r = 0; r < Mr; ++r) {
        const float* src = a + (i + r) * lda + k0;
        if (r < height) {
          for (Index p = 0; p < kc; ++p) dst[p * Mr + r] = src[p];
        } else {
          for (Index p = 0; p < kc; ++p) dst[p * Mr + r] = 0.0f;
        }
      }
    }
  }
}

template <Index Nr>
void packBPortable(const float* b, Index ldb, bool transposed, Index k0, Index kc, Index j0, Index nc, Index first,
                   Index last, float* out) {
  for (Index s = first; s < last; ++s) {
    float* dst = out + s * kc * Nr;
    const Index j = j0 + s * Nr;
    const Index width = lesser(Nr, j0 + nc - j);
    if (!transposed) {
      for (Index p = 0; p < kc; ++p) {
        const float* src = b + (k0 + p) * ldb + j;
        float* row = dst + p * Nr;
        if (width == Nr) {
          for (Index q = 0; q < Nr; ++q) row[q] = src[q];
        } else {
          for (Index q = 0; q < Nr; ++q) row[q] = q < width ? src[q] : 0.0f;
        }
      }
    } else {  // op(B)[p][j] = b[j][p]: a block of Nr source rows at a time, into the sliver's columns
      constexpr Index kBlock = 64;
      for (Index p0 = 0; p0 < kc; p0 += kBlock) {
        const Index pn = lesser(kBlock, kc - p0);
        for (Index q = 0; q < Nr; ++q) {
          const float* src = b + (j + q) * ldb + k0 + p0;
          float* col = dst + p0 * Nr + q;
          if (q < width) {
            for (Index p = 0; p < pn; ++p) col[p * Nr] = src[p];
          } else {
            for (Index p = 0; p < pn; ++p) col[p * Nr] = 0.0f;
          }
        }
      }
    }
  }
}

// Writes a finished tile acc (rows x cols of an Mr x Nr array) into c: beta 0 never reads c.
template <Index Mr, Index Nr>
void storeTile(const float* acc, float* c, Index ldc, Index rows, Index cols, float beta) {
  for (Index r = 0; r < rows; ++r) {
    float* row = c + r * ldc;
    const float* tile = acc + r * Nr;
    if (beta == 0.0f) {
      for (Index q = 0; q < cols; ++q) row[q] = tile[q];
    } else {
      for (Index q = 0; q < cols; ++q) row[q] = fusedMultiplyAdd(beta, row[q], tile[q]);
    }
  }
}

// ---- thin products: matrix-vector work in a fixed order ------------------------------------------

// c = beta * c, without reading c when beta is 0.
void scaleRows(Index m, Index n, float beta, float* c, Index ldc) {
  for (Index i = 0; i < m; ++i) {
    float* row = c + i * ldc;
    if (beta == 0.0f) {
      for (Index j = 0; j < n; ++j) row[j] = 0.0f;
    } else if (beta != 1.0f) {
      for (Index j = 0; j < n; ++j) row[j] *= beta;
    }
  }
}

// L floats as one value of GCC's vector extension: compiled to the unit's widest registers (one zmm,
// one ymm, or several xmm), without relying on the auto-vectoriser.
template <Index L>
struct Lanes {
  typedef float type __attribute__((vector_size(4 * L)));
};

// Dot products of R contiguous rows of A with C contiguous rows of B (a layer's weights), each summed
// lane-wise in one L-float vector and its lanes combined pairwise at the end: c[i][j] = sum_p a[i][p]
// b[j][p]. R x C independent sums hide the FMA latency, and C rows of B in flight at once keep several
// memory streams busy when one input row meets a large weight matrix (the live repair's tick). An
// element's sum does not depend on R or C: the blocking changes no bit.
template <Index L, Index R, Index C>
void dotBlock(const float* const* rows, const float* const* cols, Index k, float* sums) {
  using V = typename Lanes<L>::type;
  V acc[R][C];
#pragma GCC unroll 16
  for (Index r = 0; r < R; ++r)
#pragma GCC unroll 16
    for (Index c = 0; c < C; ++c) acc[r][c] = V{};
  const auto step = [&](const float* const* x, const float* const* w, Index at) {
    V xv[R], wv[C];
#pragma GCC unroll 16
    for (Index r = 0; r < R; ++r) __builtin_memcpy(&xv[r], x[r] + at, sizeof(V));
#pragma GCC unroll 16
    for (Index c = 0; c < C; ++c) __builtin_memcpy(&wv[c], w[c] + at, sizeof(V));
#pragma GCC unroll 16
    for (Index r = 0; r < R; ++r)
#pragma GCC unroll 16
      for (Index c = 0; c < C; ++c) acc[r][c] += xv[r] * wv[c];
  };
  Index p = 0;
  for (; p + L <= k; p += L) step(rows, cols, p);
  if (p < k) {  // the k tail, through zero-padded copies
    float tailRows[R][L], tailCols[C][L];
    const float* x[R];
    const float* w[C];
    for (Index r = 0; r < R; ++r) {
      for (Index l = 0; l < L; ++l) tailRows[r][l] = p + l < k ? rows[r][p + l] : 0.0f;
      x[r] = tailRows[r];
    }
    for (Index c = 0; c < C; ++c) {
      for (Index l = 0; l < L; ++l) tailCols[c][l] = p + l < k ? cols[c][p + l] : 0.0f;
      w[c] = tailCols[c];
    }
    step(x, w, 0);
  }
  for (Index r = 0; r < R; ++r)
    for (Index c = 0; c < C; ++c) {
      float lanes[L];
      __builtin_memcpy(lanes, &acc[r][c], sizeof(V));
      for (Index width = L / 2; width > 0; width /= 2)
        for (Index l = 0; l < width; ++l) lanes[l] += lanes[l + width];
      sums[r * C + c] = lanes[0];
    }
}

// c[i0 .. i0+R)[j0 .. j0+C) = beta c + the dot products, with the rows of A and B given.
template <Index L, Index R, Index C>
void dotTile(const float* a, Index lda, const float* b, Index ldb, Index k, float beta, float* c, Index ldc, Index i0,
             Index j0) {
  const float* rows[R];
  const float* cols[C];
  for (Index r = 0; r < R; ++r) rows[r] = a + (i0 + r) * lda;
  for (Index q = 0; q < C; ++q) cols[q] = b + (j0 + q) * ldb;
  float sums[R * C];
  dotBlock<L, R, C>(rows, cols, k, sums);
  for (Index r = 0; r < R; ++r)
    for (Index q = 0; q < C; ++q) {
      float& out = c[(i0 + r) * ldc + j0 + q];
      out = beta == 0.0f ? sums[r * C + q] : beta * out + sums[r * C + q];
    }
}

// Rows [i0, i0 + R) of c against every row of B, C at a time, then the rest one by one.
template <Index L, Index R, Index C>
void dotRowBlock(const float* a, Index lda, const float* b, Index ldb, Index n, Index k, float beta, float* c,
                 Index ldc, Index i0) {
  Index j = 0;
  for (; j + C <= n; j += C) dotTile<L, R, C>(a, lda, b, ldb, k, beta, c, ldc, i0, j);
  for (; j < n; ++j) dotTile<L, R, 1>(a, lda, b, ldb, k, beta, c, ldc, i0, j);
}

// L lanes (a vector register), R rows of A and C rows of B per dot tile (see dotBlock).
template <Index L, Index R, Index C>
void thinProductPortable(bool transposeA, bool transposeB, Index m, Index n, Index k, const float* a, Index lda,
                         const float* b, Index ldb, float beta, float* c, Index ldc) {
  if (transposeB && !transposeA) {
    // c[i][j] = beta c[i][j] + dot(a row i, b row j): the forward pass of a layer (x W^T).
    Index i = 0;
    for (; i + R <= m; i += R) dotRowBlock<L, R, C>(a, lda, b, ldb, n, k, beta, c, ldc, i);
    for (; i < m; ++i) dotRowBlock<L, 1, C>(a, lda, b, ldb, n, k, beta, c, ldc, i);
    return;
  }
  scaleRows(m, n, beta, c, ldc);
  if (!transposeB) {
    // c[i][:] += op(A)[i][p] b[p][:], p after p: B and (when transposed) A are read once, row by row,
    // while c (m x n with m < 8 or n < 16) stays in L1; vectorised along c's rows.
    for (Index p = 0; p < k; ++p) {
      const float* src = b + p * ldb;
      for (Index i = 0; i < m; ++i) {
        const float factor = transposeA ? a[p * lda + i] : a[i * lda + p];
        float* row = c + i * ldc;
        float* __restrict out = row;
        for (Index j = 0; j < n; ++j) out[j] += factor * src[j];
      }
    }
    return;
  }
  // Both transposed (no layer uses it): c[i][j] += a[p][i] b[j][p], in p order.
  for (Index i = 0; i < m; ++i)
    for (Index j = 0; j < n; ++j) {
      float sum = 0.0f;
      for (Index p = 0; p < k; ++p) sum += a[p * lda + i] * b[j * ldb + p];
      c[i * ldc + j] += sum;
    }
}

// ---- element-wise passes (Kernels documents each) --------------------------------------------------

// Pointers are __restrict (a pass never aliases its operands) and every branch is a select of values
// computed unconditionally, so the compiler vectorises each loop to the family's width.
void addBiasPortable(float* __restrict row, const float* __restrict bias, Index n) {
  for (Index j = 0; j < n; ++j) row[j] += bias[j];
}

void addBiasReluPortable(float* __restrict row, const float* __restrict bias, Index n) {
  for (Index j = 0; j < n; ++j) {
    const float x = row[j] + bias[j];
    row[j] = x > 0.0f ? x : 0.0f;
  }
}

void addBiasReluKeepPortable(float* __restrict row, const float* __restrict bias, const float* __restrict keep,
                             Index n) {
  for (Index j = 0; j < n; ++j) {
    const float x = row[j] + bias[j];
    row[j] = (x > 0.0f ? x : 0.0f) * keep[j];
  }
}

void reluBackwardPortable(const float* __restrict y, float* __restrict g, Index n, float keepScale,
                          float* __restrict biasGrad) {
  if (biasGrad == nullptr) {
    for (Index j = 0; j < n; ++j) {
      const float scaled = g[j] * keepScale;
      g[j] = y[j] > 0.0f ? scaled : 0.0f;
    }
    return;
  }
  for (Index j = 0; j < n; ++j) {
    const float scaled = g[j] * keepScale;
    const float d = y[j] > 0.0f ? scaled : 0.0f;
    g[j] = d;
    biasGrad[j] += d;
  }
}

void tanhBackwardPortable(const float* __restrict y, float* __restrict g, Index n, float* __restrict biasGrad) {
  if (biasGrad == nullptr) {
    for (Index j = 0; j < n; ++j) g[j] *= 1.0f - y[j] * y[j];
    return;
  }
  for (Index j = 0; j < n; ++j) {
    const float d = g[j] * (1.0f - y[j] * y[j]);
    g[j] = d;
    biasGrad[j] += d;
  }
}

void accumulatePortable(const float* __restrict g, Index n, float* __restrict biasGrad) {
  for (Index j = 0; j < n; ++j) biasGrad[j] += g[j];
}

// splitmix64: the dropout masks' counter-based generator (DropoutMask documents the stream).
inline std::uint64_t splitmix64(std::uint64_t x) {
  x *= 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// out[i] = keep-scale or 0 for entries first .. first+count-1: entry e is the low (even e) or high
// (odd e) half of splitmix64(base + e / 2), dropped when below `below`.
void dropoutKeepPortable(std::uint64_t base, std::uint64_t first, Index count, std::uint32_t below, float scale,
                         float* out) {
  if (count <= 0) return;
  std::uint64_t entry = first;
  const std::uint64_t end = first + static_cast<std::uint64_t>(count);
  if (entry % 2 != 0) {  // the slice starts on the high half of a pair
    *out++ = static_cast<std::uint32_t>(splitmix64(base + entry / 2) >> 32) < below ? 0.0f : scale;
    ++entry;
  }
  const std::uint64_t firstPair = entry / 2;
  const Index pairs = static_cast<Index>((end - entry) / 2);
  for (Index i = 0; i < pairs; ++i) {
    const std::uint64_t bits = splitmix64(base + firstPair + static_cast<std::uint64_t>(i));
    out[2 * i] = static_cast<std::uint32_t>(bits) < below ? 0.0f : scale;
    out[2 * i + 1] = static_cast<std::uint32_t>(bits >> 32) < below ? 0.0f : scale;
  }
  entry += 2 * static_cast<std::uint64_t>(pairs);
  if (entry < end) out[2 * pairs] = static_cast<std::uint32_t>(splitmix64(base + entry / 2)) < below ? 0.0f : scale;
}

float squareRoot(float x) { return __builtin_sqrtf(x); }  // a builtin: no libm call, vectorisable

void adamPortable(float* __restrict value, const float* __restrict grad, float* __restrict first,
                  float* __restrict second, Index n, const AdamStep& s) {
  const float oneMinusBeta1 = 1.0f - s.beta1, oneMinusBeta2 = 1.0f - s.beta2;
  for (Index j = 0; j < n; ++j) {
    const float gradient = grad[j] + s.weightDecay * value[j];
    const float m = first[j] * s.beta1 + gradient * oneMinusBeta1;
    const float v = second[j] * s.beta2 + gradient * gradient * oneMinusBeta2;
    first[j] = m;
    second[j] = v;
    value[j] -= s.stepSize * (m / (squareRoot(v) / s.correction2Sqrt + s.epsilon));
  }
}

// A family's table: its GEMM and thin kernel, and the element-wise passes above compiled for it.
// constexpr, so each table is constant-initialised data (no code runs to build it).
constexpr Kernels familyTable(KernelKind kind, const char* description, GemmKernel gemm,
                              decltype(Kernels::thinProduct) thinProduct) {
  return Kernels{kind,
                 description,
                 gemm,
                 thinProduct,
                 addBiasPortable,
                 addBiasReluPortable,
                 addBiasReluKeepPortable,
                 reluBackwardPortable,
                 tanhBackwardPortable,
                 accumulatePortable,
                 dropoutKeepPortable,
                 adamPortable};
}

}  // namespace
}  // namespace corimp::nn
