#pragma once
// Private to nn/: one kernel family's functions, as a table of plain function pointers.
//
// Each family's translation unit (generic.cpp, avx2.cpp, avx512.cpp) is compiled with its own target
// flags and defines one table; everything that calls through a table (sgemm.cpp's blocking and
// threads, the layers, Adam) is compiled with the package's portable flags. Calls go through a
// pointer once per register tile or per row, so the indirection costs nothing measurable.
//
// Rule for the family units: every function they define has internal linkage, and they use no
// inline function or template from outside (std::, Eigen). The linker keeps a single copy of such a
// function for the whole program and could keep the AVX-512 one for the generic path; the ctest
// kernel_objects_are_self_contained checks the objects for it.

#include <cstddef>
#include <cstdint>

#include "corimp/nn/kernel.h"

namespace corimp::nn {

/// The register-tile GEMM of a family: BLIS-style packing of op(A) into MR-row slivers and op(B) into
/// NR-column slivers, and the micro-kernel that multiplies one pair of slivers.
struct GemmKernel {
  std::ptrdiff_t mr, nr;  ///< register tile
  std::ptrdiff_t kc, mc;  ///< cache blocks: a kc x nr sliver of B stays in L1, mc x kc of A in L2

  /// Packs op(A)[i0:i0+mc, k0:k0+kc] as ceil(mc/MR) slivers of kc x MR values, zero past mc.
  void (*packA)(const float* a, std::ptrdiff_t lda, bool transposed, std::ptrdiff_t i0, std::ptrdiff_t mc,
                std::ptrdiff_t k0, std::ptrdiff_t kc, float* out);
  /// Packs slivers [first, last) of op(B)[k0:k0+kc, j0:j0+nc], each kc x NR values, zero past nc;
  /// sliver s lands at out + s * kc * NR.
  void (*packB)(const float* b, std::ptrdiff_t ldb, bool transposed, std::ptrdiff_t k0, std::ptrdiff_t kc,
                std::ptrdiff_t j0, std::ptrdiff_t nc, std::ptrdiff_t first, std::ptrdiff_t last, float* out);
  /// c[0:rows, 0:cols] = beta * c + (A sliver)(B sliver); rows <= MR, cols <= NR; beta 0 never reads c.
  void (*micro)(std::ptrdiff_t kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc, std::ptrdiff_t rows,
                std::ptrdiff_t cols, float beta);
};

/// The scalars of one Adam step (torch.optim.Adam's single-tensor formula; see adam.cpp).
struct AdamStep {
  float beta1, beta2, stepSize, correction2Sqrt, epsilon, weightDecay;
};

struct Kernels {
  KernelKind kind;
  const char* description;  ///< what the family's GEMM is, for --version
  GemmKernel gemm;

  /// sgemm's contract (row-major, op transposes, beta 0 never reads c) for products too thin for the
  /// register tile: matrix-vector work, on the calling thread, in a fixed summation order.
  void (*thinProduct)(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k,
                      const float* a, std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c,
                      std::ptrdiff_t ldc);

  // Element-wise passes over one row of n values; every entry is computed on its own, so any split
  // of a matrix over threads gives the same bits.
  void (*addBias)(float* row, const float* bias, std::ptrdiff_t n);                             ///< row += bias
  void (*addBiasRelu)(float* row, const float* bias, std::ptrdiff_t n);                         ///< max(row + bias, 0)
  void (*addBiasReluKeep)(float* row, const float* bias, const float* keep, std::ptrdiff_t n);  ///< ... * keep
  /// g = y > 0 ? g * keepScale : 0, then biasGrad += g when biasGrad is not null.
  void (*reluBackward)(const float* y, float* g, std::ptrdiff_t n, float keepScale, float* biasGrad);
  /// g *= 1 - y * y, then biasGrad += g when biasGrad is not null.
  void (*tanhBackward)(const float* y, float* g, std::ptrdiff_t n, float* biasGrad);
  /// biasGrad += g.
  void (*accumulate)(const float* g, std::ptrdiff_t n, float* biasGrad);
  /// Dropout keep factors (0 or scale) of mask entries first .. first+count-1 (DropoutMask::fill).
  void (*dropoutKeep)(std::uint64_t base, std::uint64_t first, std::ptrdiff_t count, std::uint32_t below, float scale,
                      float* out);
  /// One Adam step on n parameters with their gradients and both moments.
  void (*adam)(float* value, const float* grad, float* first, float* second, std::ptrdiff_t n, const AdamStep& s);
};

extern const Kernels kGenericKernels;
extern const Kernels kAvx2Kernels;
extern const Kernels kAvx512Kernels;

/// The family in use (activeKernel()'s table).
const Kernels& kernels();

}  // namespace corimp::nn
