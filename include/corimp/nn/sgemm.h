#pragma once
// Our own single-precision GEMM, used by every nn/ layer.
//
// Why not just cblas_sgemm: OpenBLAS's threads spin against our OpenMP team for the same two cores,
// its results may change with its thread count, and the machines this runs on pin it to its 256-bit
// Haswell kernels (OPENBLAS_CORETYPE=Haswell), half of what AVX-512 FMA units can do. Our MLPs spend
// most of their time in GEMMs of a few fixed shapes, so a small BLIS-style kernel pays for itself.
// The kernel family (AVX-512, AVX2+FMA or plain C++) is chosen at run time (corimp/nn/kernel.h);
// products too thin for its register tile (m < 8 or n < 16) run the family's matrix-vector kernel on
// the calling thread. Any number of threads gives the same bits: each element of c is summed by one
// thread in a fixed order.

#include <cstddef>

namespace corimp::nn {

/// c = op(a) * op(b) + beta * c, all row-major, with op(a) m x k and op(b) k x n; op transposes when
/// asked. beta == 0 never reads c, so c may hold garbage (even NaN). Threads: as many as OpenBLAS is set
/// to use (OPENBLAS_NUM_THREADS / openblas_set_num_threads), so one knob governs every GEMM; small
/// and thin products run on the calling thread.
void sgemm(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
           std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc);

/// The same product by cblas_sgemm (the reference the tests and benches compare against).
void sgemmBlas(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
               std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc);

}  // namespace corimp::nn
