#pragma once
// Our own single-precision GEMM, used by every nn/ layer.
//
// Why not just cblas_sgemm: the machines this runs on set OPENBLAS_CORETYPE=Haswell (older OpenBLAS
// builds misbehave on these processors), which limits OpenBLAS to 256-bit kernels — half of what the
// AVX-512 FMA units can do. Our MLPs spend most of their time in GEMMs of a few fixed shapes, so a
// small AVX-512 kernel (BLIS-style packing, a 12x32 register tile) pays for itself twice over.
// Products too thin for the tile (m < 8 or n < 16) run Eigen's kernels on the calling thread; builds
// without AVX-512 use cblas_sgemm for the rest.

#include <cstddef>

namespace corimp::nn {

/// c = op(a) * op(b) + beta * c, all row-major, with op(a) m x k and op(b) k x n; op transposes when
/// asked. beta == 0 never reads c, so c may hold garbage (even NaN). Threads: as many as OpenBLAS is set
/// to use (OPENBLAS_NUM_THREADS / openblas_set_num_threads), so one knob governs every GEMM; small
/// and thin products run on the calling thread.
void sgemm(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
           std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c, std::ptrdiff_t ldc);

/// The same product by cblas_sgemm (the reference the tests and benches compare against).
void sgemmBlas(bool transposeA, bool transposeB, std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k,
               const float* a, std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float beta, float* c,
               std::ptrdiff_t ldc);

}  // namespace corimp::nn
